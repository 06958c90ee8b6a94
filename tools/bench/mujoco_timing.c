/* Times MuJoCo on the states of a text file, as its users call it from C: mj_kinematics
 * (poses), mj_rne with accelerations (inverse dynamics), mj_crb (composite inertia, the
 * factorization-free part of M), mj_forward (forward dynamics, which also builds and factors M).
 * Usage: mujoco_timing MODEL.xml STATES.txt REPETITIONS, a state per line: qpos then qvel,
 * qacc, ctrl-free generalized forces (MuJoCo conventions). Prints JSON, ns per call. */
#include <mujoco/mujoco.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

static double now(void) {
    struct timespec t;
    clock_gettime(CLOCK_MONOTONIC, &t);
    return t.tv_sec * 1e9 + t.tv_nsec;
}

int main(int argc, char **argv) {
    if (argc != 4) {
        fprintf(stderr, "usage: mujoco_timing MODEL.xml STATES.txt REPETITIONS\n");
        return 2;
    }
    char error[1000];
    mjModel *m = mj_loadXML(argv[1], NULL, error, sizeof error);
    if (!m) {
        fprintf(stderr, "%s\n", error);
        return 2;
    }
    mjData *d = mj_makeData(m);
    int reps = atoi(argv[3]);
    FILE *f = fopen(argv[2], "r");
    int n = 0, width = m->nq + 3 * m->nv;
    double *states = malloc(sizeof(double) * width * 64);
    while (n < 64) {
        int k = 0;
        for (; k < width; ++k)
            if (fscanf(f, "%lf", &states[n * width + k]) != 1) break;
        if (k < width) break;
        ++n;
    }
    fclose(f);
    double *result = malloc(sizeof(double) * m->nv);
    double sink = 0, times[4];
    for (int which = 0; which < 4; ++which) {
        double start = 0;
        for (int r = -1; r < reps; ++r) {
            if (r == 0) start = now();
            for (int s = 0; s < n; ++s) {
                const double *x = states + s * width;
                memcpy(d->qpos, x, sizeof(double) * m->nq);
                memcpy(d->qvel, x + m->nq, sizeof(double) * m->nv);
                memcpy(d->qacc, x + m->nq + m->nv, sizeof(double) * m->nv);
                memcpy(d->qfrc_applied, x + m->nq + 2 * m->nv, sizeof(double) * m->nv);
                switch (which) {
                case 0: mj_kinematics(m, d); sink += d->xpos[3]; break;
                case 1: mj_kinematics(m, d); mj_comPos(m, d); mj_comVel(m, d); mj_rne(m, d, 1, result); sink += result[0]; break;
                case 2: mj_kinematics(m, d); mj_comPos(m, d); mj_crb(m, d); sink += d->M[0]; break;
                case 3: mj_forward(m, d); sink += d->qacc[0]; break;
                }
            }
        }
        times[which] = (now() - start) / ((double)reps * n);
    }
    printf("{\"fk\": %.1f, \"rnea\": %.1f, \"crba\": %.1f, \"aba\": %.1f}\n", times[0], times[1], times[2], times[3]);
    fprintf(stderr, "(checksum %g)\n", sink);
    mj_deleteData(d);
    mj_deleteModel(m);
    return 0;
}
