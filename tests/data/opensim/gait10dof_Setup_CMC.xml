<?xml version="1.0" encoding="UTF-8"?>
<OpenSimDocument Version="40000">
	<CMCTool name="walk">
		<model_file>../../models/opensim/gait10dof18musc_subject01.osim</model_file>
		<replace_force_set>false</replace_force_set>
		<force_set_files>gait10dof_Reserve_Actuators.xml</force_set_files>
		<results_directory>ResultsCMC_gait10dof</results_directory>
		<output_precision>8</output_precision>
		<initial_time>0.6</initial_time>
		<final_time>1.9</final_time>
		<solve_for_equilibrium_for_auxiliary_states>true</solve_for_equilibrium_for_auxiliary_states>
		<maximum_number_of_integrator_steps>20000</maximum_number_of_integrator_steps>
		<maximum_integrator_step_size>1</maximum_integrator_step_size>
		<minimum_integrator_step_size>1e-8</minimum_integrator_step_size>
		<integrator_error_tolerance>1e-5</integrator_error_tolerance>
		<AnalysisSet name="Analyses">
			<objects />
			<groups />
		</AnalysisSet>
		<ControllerSet name="Controllers">
			<objects />
			<groups />
		</ControllerSet>
		<external_loads_file>gait10dof_walk_grf.xml</external_loads_file>
		<desired_points_file />
		<desired_kinematics_file>gait10dof_walk_ik.mot</desired_kinematics_file>
		<task_set_file>gait10dof_CMC_Tasks.xml</task_set_file>
		<constraints_file />
		<rra_controls_file />
		<lowpass_cutoff_frequency>6</lowpass_cutoff_frequency>
		<cmc_time_window>0.005</cmc_time_window>
		<use_fast_optimization_target>true</use_fast_optimization_target>
		<optimizer_algorithm>ipopt</optimizer_algorithm>
		<numerical_derivative_step_size>1e-05</numerical_derivative_step_size>
		<optimization_convergence_tolerance>1e-05</optimization_convergence_tolerance>
		<optimizer_max_iterations>1000</optimizer_max_iterations>
		<optimizer_print_level>0</optimizer_print_level>
		<use_verbose_printing>false</use_verbose_printing>
	</CMCTool>
</OpenSimDocument>
