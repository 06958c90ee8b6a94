<?xml version="1.0" encoding="UTF-8" ?>
<OpenSimDocument Version="40000">
	<AnalyzeTool name="walk">
		<model_file>../../models/opensim/gait10dof18musc_subject01.osim</model_file>
		<replace_force_set>false</replace_force_set>
		<force_set_files>gait10dof_Reserve_Actuators.xml</force_set_files>
		<results_directory>ResultsJR10</results_directory>
		<output_precision>8</output_precision>
		<initial_time>0.5</initial_time>
		<final_time>1.5</final_time>
		<solve_for_equilibrium_for_auxiliary_states>false</solve_for_equilibrium_for_auxiliary_states>
		<AnalysisSet name="Analyses">
			<objects>
				<JointReaction name="JointReaction">
					<on>true</on>
					<start_time>-Inf</start_time>
					<end_time>Inf</end_time>
					<step_interval>10</step_interval>
					<in_degrees>true</in_degrees>
					<forces_file>ResultsSO/walk_StaticOptimization_force.sto</forces_file>
					<joint_names>hip_r knee_r ankle_r</joint_names>
					<apply_on_bodies>child</apply_on_bodies>
					<express_in_frame>child</express_in_frame>
				</JointReaction>
			</objects>
			<groups />
		</AnalysisSet>
		<ControllerSet name="Controllers">
			<objects />
			<groups />
		</ControllerSet>
		<external_loads_file>gait10dof_walk_grf.xml</external_loads_file>
		<coordinates_file>gait10dof_walk_ik.mot</coordinates_file>
		<lowpass_cutoff_frequency_for_coordinates>6</lowpass_cutoff_frequency_for_coordinates>
	</AnalyzeTool>
</OpenSimDocument>
