<?xml version="1.0" encoding="UTF-8" ?>
<OpenSimDocument Version="40000">
	<AnalyzeTool name="walk">
		<model_file>../../models/opensim/gait10dof18musc_subject01.osim</model_file>
		<replace_force_set>false</replace_force_set>
		<force_set_files>gait10dof_Reserve_Actuators.xml</force_set_files>
		<results_directory>ResultsSOStates</results_directory>
		<output_precision>8</output_precision>
		<initial_time>0.5</initial_time>
		<final_time>1.5</final_time>
		<solve_for_equilibrium_for_auxiliary_states>false</solve_for_equilibrium_for_auxiliary_states>
		<AnalysisSet name="Analyses">
			<objects>
				<StaticOptimization name="StaticOptimization">
					<on>true</on>
					<start_time>-Inf</start_time>
					<end_time>Inf</end_time>
					<step_interval>1</step_interval>
					<in_degrees>true</in_degrees>
					<use_model_force_set>true</use_model_force_set>
					<activation_exponent>2</activation_exponent>
					<use_muscle_physiology>true</use_muscle_physiology>
					<optimizer_convergence_criterion>0.0001</optimizer_convergence_criterion>
					<optimizer_max_iterations>100</optimizer_max_iterations>
				</StaticOptimization>
			</objects>
			<groups />
		</AnalysisSet>
		<ControllerSet name="Controllers">
			<objects />
			<groups />
		</ControllerSet>
		<external_loads_file>gait10dof_walk_grf.xml</external_loads_file>
		<states_file>gait10dof_walk_states.sto</states_file>
		<lowpass_cutoff_frequency_for_coordinates>-1</lowpass_cutoff_frequency_for_coordinates>
	</AnalyzeTool>
</OpenSimDocument>
