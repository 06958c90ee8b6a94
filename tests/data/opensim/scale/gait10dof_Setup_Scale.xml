<?xml version="1.0" encoding="UTF-8" ?>
<OpenSimDocument Version="40000">
	<ScaleTool name="gait10dof_subject01">
		<mass>75</mass>
		<height>-1</height>
		<age>-1</age>
		<notes>Non-uniform femur scaling (length from hip to knee, width from knee condyles), a manual torso scale applied after the measurements, masses scaled with segment volume then to 75 kg, and a coordinate task in marker placement.</notes>
		<GenericModelMaker>
			<model_file>gait10dof18musc_subject01.osim</model_file>
			<marker_set_file>Unassigned</marker_set_file>
		</GenericModelMaker>
		<ModelScaler>
			<apply>true</apply>
			<scaling_order> measurements manualScale</scaling_order>
			<MeasurementSet>
				<objects>
					<Measurement name="torso">
						<apply>true</apply>
						<MarkerPairSet>
							<objects>
								<MarkerPair>
									<markers> V.Sacral Top.Head</markers>
								</MarkerPair>
							</objects>
						</MarkerPairSet>
						<BodyScaleSet>
							<objects>
								<BodyScale name="torso">
									<axes> X Y Z</axes>
								</BodyScale>
							</objects>
						</BodyScaleSet>
					</Measurement>
					<Measurement name="pelvis">
						<apply>true</apply>
						<MarkerPairSet>
							<objects>
								<MarkerPair>
									<markers> R.ASIS L.ASIS</markers>
								</MarkerPair>
							</objects>
						</MarkerPairSet>
						<BodyScaleSet>
							<objects>
								<BodyScale name="pelvis">
									<axes> X Y Z</axes>
								</BodyScale>
							</objects>
						</BodyScaleSet>
					</Measurement>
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
					<Measurement name="shank">
						<apply>true</apply>
						<MarkerPairSet>
							<objects>
								<MarkerPair>
									<markers> R.Knee.Lat R.Ankle.Lat</markers>
								</MarkerPair>
								<MarkerPair>
									<markers> L.Knee.Lat L.Ankle.Lat</markers>
								</MarkerPair>
							</objects>
						</MarkerPairSet>
						<BodyScaleSet>
							<objects>
								<BodyScale name="tibia_r">
									<axes> X Y Z</axes>
								</BodyScale>
								<BodyScale name="tibia_l">
									<axes> X Y Z</axes>
								</BodyScale>
							</objects>
						</BodyScaleSet>
					</Measurement>
					<Measurement name="foot">
						<apply>true</apply>
						<MarkerPairSet>
							<objects>
								<MarkerPair>
									<markers> R.Heel R.Toe.Tip</markers>
								</MarkerPair>
								<MarkerPair>
									<markers> L.Heel L.Toe.Tip</markers>
								</MarkerPair>
							</objects>
						</MarkerPairSet>
						<BodyScaleSet>
							<objects>
								<BodyScale name="talus_r">
									<axes> X Y Z</axes>
								</BodyScale>
								<BodyScale name="calcn_r">
									<axes> X Y Z</axes>
								</BodyScale>
								<BodyScale name="toes_r">
									<axes> X Y Z</axes>
								</BodyScale>
								<BodyScale name="talus_l">
									<axes> X Y Z</axes>
								</BodyScale>
								<BodyScale name="calcn_l">
									<axes> X Y Z</axes>
								</BodyScale>
								<BodyScale name="toes_l">
									<axes> X Y Z</axes>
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
					<IKMarkerTask name="Top.Head">
						<apply>true</apply>
						<weight>1</weight>
					</IKMarkerTask>
					<IKMarkerTask name="R.ASIS">
						<apply>true</apply>
						<weight>100</weight>
					</IKMarkerTask>
					<IKMarkerTask name="L.ASIS">
						<apply>true</apply>
						<weight>100</weight>
					</IKMarkerTask>
					<IKMarkerTask name="V.Sacral">
						<apply>true</apply>
						<weight>100</weight>
					</IKMarkerTask>
					<IKMarkerTask name="R.Thigh.Upper">
						<apply>true</apply>
						<weight>1</weight>
					</IKMarkerTask>
					<IKMarkerTask name="R.Thigh.Front">
						<apply>true</apply>
						<weight>1</weight>
					</IKMarkerTask>
					<IKMarkerTask name="R.Thigh.Rear">
						<apply>true</apply>
						<weight>1</weight>
					</IKMarkerTask>
					<IKMarkerTask name="R.Knee.Lat">
						<apply>true</apply>
						<weight>100</weight>
					</IKMarkerTask>
					<IKMarkerTask name="R.Knee.Med">
						<apply>true</apply>
						<weight>1</weight>
					</IKMarkerTask>
					<IKMarkerTask name="R.Shank.Upper">
						<apply>true</apply>
						<weight>1</weight>
					</IKMarkerTask>
					<IKMarkerTask name="R.Shank.Front">
						<apply>true</apply>
						<weight>1</weight>
					</IKMarkerTask>
					<IKMarkerTask name="R.Shank.Rear">
						<apply>true</apply>
						<weight>1</weight>
					</IKMarkerTask>
					<IKMarkerTask name="R.Ankle.Lat">
						<apply>true</apply>
						<weight>100</weight>
					</IKMarkerTask>
					<IKMarkerTask name="R.Ankle.Med">
						<apply>true</apply>
						<weight>1</weight>
					</IKMarkerTask>
					<IKMarkerTask name="R.Heel">
						<apply>true</apply>
						<weight>100</weight>
					</IKMarkerTask>
					<IKMarkerTask name="R.Midfoot.Sup">
						<apply>true</apply>
						<weight>1</weight>
					</IKMarkerTask>
					<IKMarkerTask name="R.Midfoot.Lat">
						<apply>true</apply>
						<weight>1</weight>
					</IKMarkerTask>
					<IKMarkerTask name="R.Toe.Lat">
						<apply>true</apply>
						<weight>1</weight>
					</IKMarkerTask>
					<IKMarkerTask name="R.Toe.Med">
						<apply>true</apply>
						<weight>1</weight>
					</IKMarkerTask>
					<IKMarkerTask name="R.Toe.Tip">
						<apply>true</apply>
						<weight>100</weight>
					</IKMarkerTask>
					<IKMarkerTask name="L.Thigh.Upper">
						<apply>true</apply>
						<weight>1</weight>
					</IKMarkerTask>
					<IKMarkerTask name="L.Thigh.Front">
						<apply>true</apply>
						<weight>1</weight>
					</IKMarkerTask>
					<IKMarkerTask name="L.Thigh.Rear">
						<apply>true</apply>
						<weight>1</weight>
					</IKMarkerTask>
					<IKMarkerTask name="L.Knee.Lat">
						<apply>true</apply>
						<weight>100</weight>
					</IKMarkerTask>
					<IKMarkerTask name="L.Knee.Med">
						<apply>true</apply>
						<weight>1</weight>
					</IKMarkerTask>
					<IKMarkerTask name="L.Shank.Upper">
						<apply>true</apply>
						<weight>1</weight>
					</IKMarkerTask>
					<IKMarkerTask name="L.Shank.Front">
						<apply>true</apply>
						<weight>1</weight>
					</IKMarkerTask>
					<IKMarkerTask name="L.Shank.Rear">
						<apply>true</apply>
						<weight>1</weight>
					</IKMarkerTask>
					<IKMarkerTask name="L.Ankle.Lat">
						<apply>true</apply>
						<weight>100</weight>
					</IKMarkerTask>
					<IKMarkerTask name="L.Ankle.Med">
						<apply>true</apply>
						<weight>1</weight>
					</IKMarkerTask>
					<IKMarkerTask name="L.Heel">
						<apply>true</apply>
						<weight>100</weight>
					</IKMarkerTask>
					<IKMarkerTask name="L.Midfoot.Sup">
						<apply>true</apply>
						<weight>1</weight>
					</IKMarkerTask>
					<IKMarkerTask name="L.Midfoot.Lat">
						<apply>true</apply>
						<weight>1</weight>
					</IKMarkerTask>
					<IKMarkerTask name="L.Toe.Lat">
						<apply>true</apply>
						<weight>1</weight>
					</IKMarkerTask>
					<IKMarkerTask name="L.Toe.Med">
						<apply>true</apply>
						<weight>1</weight>
					</IKMarkerTask>
					<IKMarkerTask name="L.Toe.Tip">
						<apply>true</apply>
						<weight>100</weight>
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
