<?xml version="1.0" encoding="UTF-8" ?>
<!-- Residual actuators on the pelvis and reserve actuators on the leg coordinates of Rajagopal2016, for static optimization benchmarks (Motus). -->
<OpenSimDocument Version="40000">
	<ForceSet name="rajagopal_reserves">
		<objects>
			<CoordinateActuator name="pelvis_tilt_residual">
				<min_control>-Inf</min_control>
				<max_control>Inf</max_control>
				<coordinate>pelvis_tilt</coordinate>
				<optimal_force>1</optimal_force>
			</CoordinateActuator>
			<CoordinateActuator name="pelvis_list_residual">
				<min_control>-Inf</min_control>
				<max_control>Inf</max_control>
				<coordinate>pelvis_list</coordinate>
				<optimal_force>1</optimal_force>
			</CoordinateActuator>
			<CoordinateActuator name="pelvis_rotation_residual">
				<min_control>-Inf</min_control>
				<max_control>Inf</max_control>
				<coordinate>pelvis_rotation</coordinate>
				<optimal_force>1</optimal_force>
			</CoordinateActuator>
			<CoordinateActuator name="pelvis_tx_residual">
				<min_control>-Inf</min_control>
				<max_control>Inf</max_control>
				<coordinate>pelvis_tx</coordinate>
				<optimal_force>1</optimal_force>
			</CoordinateActuator>
			<CoordinateActuator name="pelvis_ty_residual">
				<min_control>-Inf</min_control>
				<max_control>Inf</max_control>
				<coordinate>pelvis_ty</coordinate>
				<optimal_force>1</optimal_force>
			</CoordinateActuator>
			<CoordinateActuator name="pelvis_tz_residual">
				<min_control>-Inf</min_control>
				<max_control>Inf</max_control>
				<coordinate>pelvis_tz</coordinate>
				<optimal_force>1</optimal_force>
			</CoordinateActuator>
			<CoordinateActuator name="hip_flexion_r_reserve">
				<min_control>-Inf</min_control>
				<max_control>Inf</max_control>
				<coordinate>hip_flexion_r</coordinate>
				<optimal_force>1</optimal_force>
			</CoordinateActuator>
			<CoordinateActuator name="hip_adduction_r_reserve">
				<min_control>-Inf</min_control>
				<max_control>Inf</max_control>
				<coordinate>hip_adduction_r</coordinate>
				<optimal_force>1</optimal_force>
			</CoordinateActuator>
			<CoordinateActuator name="hip_rotation_r_reserve">
				<min_control>-Inf</min_control>
				<max_control>Inf</max_control>
				<coordinate>hip_rotation_r</coordinate>
				<optimal_force>1</optimal_force>
			</CoordinateActuator>
			<CoordinateActuator name="knee_angle_r_reserve">
				<min_control>-Inf</min_control>
				<max_control>Inf</max_control>
				<coordinate>knee_angle_r</coordinate>
				<optimal_force>1</optimal_force>
			</CoordinateActuator>
			<CoordinateActuator name="ankle_angle_r_reserve">
				<min_control>-Inf</min_control>
				<max_control>Inf</max_control>
				<coordinate>ankle_angle_r</coordinate>
				<optimal_force>1</optimal_force>
			</CoordinateActuator>
			<CoordinateActuator name="subtalar_angle_r_reserve">
				<min_control>-Inf</min_control>
				<max_control>Inf</max_control>
				<coordinate>subtalar_angle_r</coordinate>
				<optimal_force>1</optimal_force>
			</CoordinateActuator>
			<CoordinateActuator name="mtp_angle_r_reserve">
				<min_control>-Inf</min_control>
				<max_control>Inf</max_control>
				<coordinate>mtp_angle_r</coordinate>
				<optimal_force>1</optimal_force>
			</CoordinateActuator>
			<CoordinateActuator name="hip_flexion_l_reserve">
				<min_control>-Inf</min_control>
				<max_control>Inf</max_control>
				<coordinate>hip_flexion_l</coordinate>
				<optimal_force>1</optimal_force>
			</CoordinateActuator>
			<CoordinateActuator name="hip_adduction_l_reserve">
				<min_control>-Inf</min_control>
				<max_control>Inf</max_control>
				<coordinate>hip_adduction_l</coordinate>
				<optimal_force>1</optimal_force>
			</CoordinateActuator>
			<CoordinateActuator name="hip_rotation_l_reserve">
				<min_control>-Inf</min_control>
				<max_control>Inf</max_control>
				<coordinate>hip_rotation_l</coordinate>
				<optimal_force>1</optimal_force>
			</CoordinateActuator>
			<CoordinateActuator name="knee_angle_l_reserve">
				<min_control>-Inf</min_control>
				<max_control>Inf</max_control>
				<coordinate>knee_angle_l</coordinate>
				<optimal_force>1</optimal_force>
			</CoordinateActuator>
			<CoordinateActuator name="ankle_angle_l_reserve">
				<min_control>-Inf</min_control>
				<max_control>Inf</max_control>
				<coordinate>ankle_angle_l</coordinate>
				<optimal_force>1</optimal_force>
			</CoordinateActuator>
			<CoordinateActuator name="subtalar_angle_l_reserve">
				<min_control>-Inf</min_control>
				<max_control>Inf</max_control>
				<coordinate>subtalar_angle_l</coordinate>
				<optimal_force>1</optimal_force>
			</CoordinateActuator>
			<CoordinateActuator name="mtp_angle_l_reserve">
				<min_control>-Inf</min_control>
				<max_control>Inf</max_control>
				<coordinate>mtp_angle_l</coordinate>
				<optimal_force>1</optimal_force>
			</CoordinateActuator>
		</objects>
		<groups />
	</ForceSet>
</OpenSimDocument>
