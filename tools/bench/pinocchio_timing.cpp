// Times Pinocchio (header-only, -O3 -march=native) on a model and states written by
// compare_pinocchio.py. Input text format, one record per line:
//   G gx gy gz
//   J parent type ax ay az  r00 r01 r02 r10 r11 r12 r20 r21 r22  px py pz    (type: R revolute, X/Y/Z revolute about +x/+y/+z, F free, S spherical, P prismatic)
//   B joint mass cx cy cz  ixx ixy ixz iyy iyz izz  r00..r22 px py pz       (body appended to joint at placement)
//   X q... | v... | a... | tau...                                           (one state, Pinocchio conventions)
// Prints JSON: mean nanoseconds per call.
#include <pinocchio/multibody.hpp>
#include <pinocchio/algorithm/kinematics.hpp>
#include <pinocchio/algorithm/rnea.hpp>
#include <pinocchio/algorithm/crba.hpp>
#include <pinocchio/algorithm/aba.hpp>
#include <pinocchio/algorithm/rnea-derivatives.hpp>
#include <pinocchio/algorithm/aba-derivatives.hpp>
#include <chrono>
#include <fstream>
#include <iostream>
#include <sstream>

using namespace pinocchio;

static SE3 read_se3(std::istringstream &in) {
  Eigen::Matrix3d r;
  Eigen::Vector3d p;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) in >> r(i, j);
  in >> p[0] >> p[1] >> p[2];
  return SE3(r, p);
}

int main(int argc, char **argv) {
  if (argc != 3) {
    std::cerr << "usage: pinocchio_timing FILE REPETITIONS\n";
    return 2;
  }
  std::ifstream file(argv[1]);
  int reps = std::atoi(argv[2]);
  Model model;
  std::vector<std::string> state_lines;
  std::string line;
  while (std::getline(file, line)) {
    std::istringstream in(line);
    char tag;
    in >> tag;
    if (tag == 'G') {
      Eigen::Vector3d g;
      in >> g[0] >> g[1] >> g[2];
      model.gravity.linear(g);
    } else if (tag == 'J') {
      int parent;
      char type;
      Eigen::Vector3d axis;
      in >> parent >> type >> axis[0] >> axis[1] >> axis[2];
      SE3 placement = read_se3(in);
      std::string name = "j" + std::to_string(model.njoints);
      if (type == 'R') model.addJoint(parent, JointModelRevoluteUnaligned(axis), placement, name);
      else if (type == 'X') model.addJoint(parent, JointModelRX(), placement, name);
      else if (type == 'Y') model.addJoint(parent, JointModelRY(), placement, name);
      else if (type == 'Z') model.addJoint(parent, JointModelRZ(), placement, name);
      else if (type == 'P') model.addJoint(parent, JointModelPrismaticUnaligned(axis), placement, name);
      else if (type == 'S') model.addJoint(parent, JointModelSpherical(), placement, name);
      else if (type == 'F') model.addJoint(parent, JointModelFreeFlyer(), placement, name);
    } else if (tag == 'B') {
      int joint;
      double m;
      Eigen::Vector3d c;
      double ixx, ixy, ixz, iyy, iyz, izz;
      in >> joint >> m >> c[0] >> c[1] >> c[2] >> ixx >> ixy >> ixz >> iyy >> iyz >> izz;
      Eigen::Matrix3d I;
      I << ixx, ixy, ixz, ixy, iyy, iyz, ixz, iyz, izz;
      SE3 placement = read_se3(in);
      model.appendBodyToJoint(joint, Inertia(m, c, I), placement);
    } else if (tag == 'X') {
      state_lines.push_back(line.substr(1));
    }
  }
  Data data(model);
  std::vector<Eigen::VectorXd> qs, vs, as, taus;
  for (auto &s : state_lines) {
    std::istringstream in(s);
    Eigen::VectorXd q(model.nq), v(model.nv), a(model.nv), tau(model.nv);
    for (int i = 0; i < model.nq; ++i) in >> q[i];
    for (int i = 0; i < model.nv; ++i) in >> v[i];
    for (int i = 0; i < model.nv; ++i) in >> a[i];
    for (int i = 0; i < model.nv; ++i) in >> tau[i];
    qs.push_back(q); vs.push_back(v); as.push_back(a); taus.push_back(tau);
  }
  const size_t n = qs.size();
  double sink = 0;
  auto time = [&](const char *name, int r, auto &&f) {
    for (size_t k = 0; k < n; ++k) f(k);
    auto t0 = std::chrono::steady_clock::now();
    for (int i = 0; i < r; ++i)
      for (size_t k = 0; k < n; ++k) f(k);
    auto t1 = std::chrono::steady_clock::now();
    double ns = std::chrono::duration<double, std::nano>(t1 - t0).count() / (double(r) * n);
    std::cout << "\"" << name << "\": " << ns;
  };
  std::cout << "{";
  time("forward_kinematics", reps, [&](size_t k) { forwardKinematics(model, data, qs[k], vs[k], as[k]); sink += data.v[1].linear()[0]; });
  std::cout << ", ";
  time("rnea", reps, [&](size_t k) { sink += rnea(model, data, qs[k], vs[k], as[k])[0]; });
  std::cout << ", ";
  time("crba", reps, [&](size_t k) { sink += crba(model, data, qs[k], Convention::WORLD)(0, 0); });
  std::cout << ", ";
  time("aba", reps, [&](size_t k) { sink += aba(model, data, qs[k], vs[k], taus[k], Convention::WORLD)[0]; });
  std::cout << ", ";
  int dreps = std::max(1, reps / 20);
  time("rnea_derivatives", dreps, [&](size_t k) { computeRNEADerivatives(model, data, qs[k], vs[k], as[k]); sink += data.dtau_dq(0, 0); });
  std::cout << ", ";
  time("aba_derivatives", dreps, [&](size_t k) { computeABADerivatives(model, data, qs[k], vs[k], taus[k]); sink += data.ddq_dq(0, 0); });
  std::cout << "}" << std::endl;
  std::cerr << "(checksum " << sink << ")" << std::endl;
  return 0;
}
