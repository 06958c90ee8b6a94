<?xml version="1.0" encoding="UTF-8" ?>
<OpenSimDocument Version="40000">
	<ScaleTool name="gait10dof_subject01">
		<mass>75</mass>
		<height>-1</height>
		<age>-1</age>
		<GenericModelMaker>
			<model_file>gait10dof18musc_subject01.osim</model_file>
			<marker_set_file>Unassigned</marker_set_file>
		</GenericModelMaker>
		<ModelScaler>
			<apply>true</apply>
			<scaling_order> measurements manualScale</scaling_order>
			<MeasurementSet>
				<objects>
					<Measurement name="thigh_length">
						<apply>true</apply>
						<MarkerPairSet>
							<objects>
								<MarkerPair>
									<markers> R.ASIS R.Knee.Lat</markers>
								</MarkerPair>
								<MarkerPair>
									<markers> L.ASIS L.Knee.Lat</markers>
								</MarkerPair>
							</objects>
						</MarkerPairSet>
						<BodyScaleSet>
							<objects>
								<BodyScale name="femur_r">
									<axes> Y</axes>
								</BodyScale>
								<BodyScale name="femur_l">
									<axes> Y</axes>
								</BodyScale>
							</objects>
						</BodyScaleSet>
					</Measurement>
					<Measurement name="thigh_width">
						<apply>true</apply>
						<MarkerPairSet>
							<objects>
								<MarkerPair>
									<markers> R.Knee.Lat R.Knee.Med</markers>
								</MarkerPair>
								<MarkerPair>
									<markers> L.Knee.Lat L.Knee.Med</markers>
								</MarkerPair>
							</objects>
						</MarkerPairSet>
						<BodyScaleSet>
							<objects>
								<BodyScale name="femur_r">
									<axes> X Z</axes>
								</BodyScale>
								<BodyScale name="femur_l">
									<axes> X Z</axes>
								</BodyScale>
							</objects>
						</BodyScaleSet>
					</Measurement>
				</objects>
			</MeasurementSet>
			<ScaleSet>
				<objects>
					<Scale>
						<scales> 1.05 0.97 1.08</scales>
						<segment>torso</segment>
						<apply>true</apply>
					</Scale>
					<Scale>
						<scales> 2 2 2</scales>
						<segment>pelvis</segment>
						<apply>false</apply>
					</Scale>
				</objects>
			</ScaleSet>
			<marker_file>subject01_static.trc</marker_file>
			<time_range> 0.5 1.5</time_range>
			<preserve_mass_distribution>false</preserve_mass_distribution>
			<output_model_file>gait10dof_scaled_only.osim</output_model_file>
			<output_scale_file>gait10dof_scale_set.xml</output_scale_file>
		</ModelScaler>
		<MarkerPlacer>
			<apply>true</apply>
			<IKTaskSet>
				<objects>
					<IKMarkerTask name="Sternum">
						<apply>false</apply>
						<weight>1</weight>
					</IKMarkerTask>
					<IKMarkerTask name="R.Acromium">
						<apply>true</apply>
						<weight>1</weight>
					</IKMarkerTask>
					<IKMarkerTask name="L.Acromium">
						<apply>true</apply>
						<weight>1</weight>
					</IKMarkerTask>
					<IKCoordinateTask name="lumbar_extension">
						<apply>true</apply>
						<weight>10</weight>
						<value_type>manual_value</value_type>
						<value>-0.1</value>
					</IKCoordinateTask>
					<IKCoordinateTask name="ankle_angle_r">
						<apply>true</apply>
						<weight>1</weight>
						<value_type>default_value</value_type>
					</IKCoordinateTask>
				</objects>
			</IKTaskSet>
			<marker_file>subject01_static.trc</marker_file>
			<coordinate_file>Unassigned</coordinate_file>
			<time_range> 1 1.2</time_range>
			<output_motion_file>gait10dof_static_output.mot</output_motion_file>
			<output_model_file>gait10dof_scaled.osim</output_model_file>
			<output_marker_file>gait10dof_scaled_markers.xml</output_marker_file>
			<max_marker_movement>-1</max_marker_movement>
		</MarkerPlacer>
	</ScaleTool>
</OpenSimDocument>
