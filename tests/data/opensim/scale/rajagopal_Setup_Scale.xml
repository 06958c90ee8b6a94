<?xml version="1.0" encoding="UTF-8" ?>
<OpenSimDocument Version="40000">
	<ScaleTool name="rajagopal_static">
		<mass>72</mass>
		<notes>Rajagopal et al. (2016) full-body model scaled to its static trial (frames 1.0-1.5 s of static_walk_1.trc): the model markers renamed to the trial's names by rajagopal_Scale_MarkerSet.xml; torso scaled across (X Z) only; 40 wrap surfaces scaled with their bodies; the trial's arms are abducted (a T-pose), so the elbow markers are left out of the static-pose IK and the arms held at their default pose by coordinate tasks (their markers are still placed).</notes>
		<GenericModelMaker>
			<model_file>Rajagopal2016.osim</model_file>
			<marker_set_file>rajagopal_Scale_MarkerSet.xml</marker_set_file>
		</GenericModelMaker>
		<ModelScaler>
			<apply>true</apply>
			<scaling_order> measurements</scaling_order>
			<MeasurementSet>
				<objects>
					<Measurement name="pelvis">
						<apply>true</apply>
						<MarkerPairSet>
							<objects>
								<MarkerPair>
									<markers> R.ASIS L.ASIS</markers>
								</MarkerPair>
								<MarkerPair>
									<markers> R.PSIS L.PSIS</markers>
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
					<Measurement name="femur">
						<apply>true</apply>
						<MarkerPairSet>
							<objects>
								<MarkerPair>
									<markers> R_HJC R.Knee</markers>
								</MarkerPair>
								<MarkerPair>
									<markers> L_HJC L.Knee</markers>
								</MarkerPair>
							</objects>
						</MarkerPairSet>
						<BodyScaleSet>
							<objects>
								<BodyScale name="femur_r">
									<axes> X Y Z</axes>
								</BodyScale>
								<BodyScale name="femur_l">
									<axes> X Y Z</axes>
								</BodyScale>
								<BodyScale name="patella_r">
									<axes> X Y Z</axes>
								</BodyScale>
								<BodyScale name="patella_l">
									<axes> X Y Z</axes>
								</BodyScale>
							</objects>
						</BodyScaleSet>
					</Measurement>
					<Measurement name="tibia">
						<apply>true</apply>
						<MarkerPairSet>
							<objects>
								<MarkerPair>
									<markers> R.Knee R.Ankle</markers>
								</MarkerPair>
								<MarkerPair>
									<markers> L.Knee L.Ankle</markers>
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
								<BodyScale name="talus_r">
									<axes> X Y Z</axes>
								</BodyScale>
								<BodyScale name="talus_l">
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
									<markers> R.Heel R.Toe</markers>
								</MarkerPair>
								<MarkerPair>
									<markers> L.Heel L.Toe</markers>
								</MarkerPair>
							</objects>
						</MarkerPairSet>
						<BodyScaleSet>
							<objects>
								<BodyScale name="calcn_r">
									<axes> X Y Z</axes>
								</BodyScale>
								<BodyScale name="calcn_l">
									<axes> X Y Z</axes>
								</BodyScale>
								<BodyScale name="toes_r">
									<axes> X Y Z</axes>
								</BodyScale>
								<BodyScale name="toes_l">
									<axes> X Y Z</axes>
								</BodyScale>
							</objects>
						</BodyScaleSet>
					</Measurement>
					<Measurement name="torso_width">
						<apply>true</apply>
						<MarkerPairSet>
							<objects>
								<MarkerPair>
									<markers> R.Shoulder L.Shoulder</markers>
								</MarkerPair>
							</objects>
						</MarkerPairSet>
						<BodyScaleSet>
							<objects>
								<BodyScale name="torso">
									<axes> X Z</axes>
								</BodyScale>
							</objects>
						</BodyScaleSet>
					</Measurement>
					<Measurement name="humerus">
						<apply>true</apply>
						<MarkerPairSet>
							<objects>
								<MarkerPair>
									<markers> R.Shoulder R.Elbow</markers>
								</MarkerPair>
								<MarkerPair>
									<markers> L.Shoulder L.Elbow</markers>
								</MarkerPair>
							</objects>
						</MarkerPairSet>
						<BodyScaleSet>
							<objects>
								<BodyScale name="humerus_r">
									<axes> X Y Z</axes>
								</BodyScale>
								<BodyScale name="humerus_l">
									<axes> X Y Z</axes>
								</BodyScale>
							</objects>
						</BodyScaleSet>
					</Measurement>
					<Measurement name="forearm">
						<apply>true</apply>
						<MarkerPairSet>
							<objects>
								<MarkerPair>
									<markers> R.Elbow R.MElbow</markers>
								</MarkerPair>
							</objects>
						</MarkerPairSet>
						<BodyScaleSet>
							<objects>
								<BodyScale name="ulna_r">
									<axes> X Y Z</axes>
								</BodyScale>
								<BodyScale name="radius_r">
									<axes> X Y Z</axes>
								</BodyScale>
								<BodyScale name="hand_r">
									<axes> X Y Z</axes>
								</BodyScale>
								<BodyScale name="ulna_l">
									<axes> X Y Z</axes>
								</BodyScale>
								<BodyScale name="radius_l">
									<axes> X Y Z</axes>
								</BodyScale>
								<BodyScale name="hand_l">
									<axes> X Y Z</axes>
								</BodyScale>
							</objects>
						</BodyScaleSet>
					</Measurement>
				</objects>
			</MeasurementSet>
			<marker_file>static_walk_1.trc</marker_file>
			<time_range> 1 1.5</time_range>
			<preserve_mass_distribution>true</preserve_mass_distribution>
			<output_model_file>rajagopal_scaled_only.osim</output_model_file>
			<output_scale_file>rajagopal_scale_set.xml</output_scale_file>
		</ModelScaler>
		<MarkerPlacer>
			<apply>true</apply>
			<IKTaskSet>
				<objects>
					<IKMarkerTask name="R.ASIS">
						<apply>true</apply>
						<weight>10</weight>
					</IKMarkerTask>
					<IKMarkerTask name="L.ASIS">
						<apply>true</apply>
						<weight>10</weight>
					</IKMarkerTask>
					<IKMarkerTask name="R.PSIS">
						<apply>true</apply>
						<weight>10</weight>
					</IKMarkerTask>
					<IKMarkerTask name="L.PSIS">
						<apply>true</apply>
						<weight>10</weight>
					</IKMarkerTask>
					<IKMarkerTask name="R_HJC">
						<apply>true</apply>
						<weight>10</weight>
					</IKMarkerTask>
					<IKMarkerTask name="L_HJC">
						<apply>true</apply>
						<weight>10</weight>
					</IKMarkerTask>
					<IKMarkerTask name="R.Knee">
						<apply>true</apply>
						<weight>1</weight>
					</IKMarkerTask>
					<IKMarkerTask name="L.Knee">
						<apply>true</apply>
						<weight>1</weight>
					</IKMarkerTask>
					<IKMarkerTask name="R.MKnee">
						<apply>true</apply>
						<weight>1</weight>
					</IKMarkerTask>
					<IKMarkerTask name="L.MKnee">
						<apply>true</apply>
						<weight>1</weight>
					</IKMarkerTask>
					<IKMarkerTask name="R.Ankle">
						<apply>true</apply>
						<weight>1</weight>
					</IKMarkerTask>
					<IKMarkerTask name="L.Ankle">
						<apply>true</apply>
						<weight>1</weight>
					</IKMarkerTask>
					<IKMarkerTask name="R.MAnkle">
						<apply>true</apply>
						<weight>1</weight>
					</IKMarkerTask>
					<IKMarkerTask name="L.MAnkle">
						<apply>true</apply>
						<weight>1</weight>
					</IKMarkerTask>
					<IKMarkerTask name="R.Heel">
						<apply>true</apply>
						<weight>1</weight>
					</IKMarkerTask>
					<IKMarkerTask name="L.Heel">
						<apply>true</apply>
						<weight>1</weight>
					</IKMarkerTask>
					<IKMarkerTask name="R.Toe">
						<apply>true</apply>
						<weight>1</weight>
					</IKMarkerTask>
					<IKMarkerTask name="L.Toe">
						<apply>true</apply>
						<weight>1</weight>
					</IKMarkerTask>
					<IKMarkerTask name="R.MT5">
						<apply>true</apply>
						<weight>1</weight>
					</IKMarkerTask>
					<IKMarkerTask name="L.MT5">
						<apply>true</apply>
						<weight>1</weight>
					</IKMarkerTask>
					<IKMarkerTask name="R.Shoulder">
						<apply>true</apply>
						<weight>1</weight>
					</IKMarkerTask>
					<IKMarkerTask name="L.Shoulder">
						<apply>true</apply>
						<weight>1</weight>
					</IKMarkerTask>
					<IKMarkerTask name="R.Elbow">
						<apply>false</apply>
						<weight>1</weight>
					</IKMarkerTask>
					<IKMarkerTask name="L.Elbow">
						<apply>false</apply>
						<weight>1</weight>
					</IKMarkerTask>
					<IKMarkerTask name="R.MElbow">
						<apply>false</apply>
						<weight>1</weight>
					</IKMarkerTask>
					<IKMarkerTask name="L.MElbow">
						<apply>false</apply>
						<weight>1</weight>
					</IKMarkerTask>
					<IKCoordinateTask name="subtalar_angle_r">
						<apply>true</apply>
						<weight>100</weight>
						<value_type>default_value</value_type>
					</IKCoordinateTask>
					<IKCoordinateTask name="subtalar_angle_l">
						<apply>true</apply>
						<weight>100</weight>
						<value_type>default_value</value_type>
					</IKCoordinateTask>
					<IKCoordinateTask name="mtp_angle_r">
						<apply>true</apply>
						<weight>100</weight>
						<value_type>default_value</value_type>
					</IKCoordinateTask>
					<IKCoordinateTask name="mtp_angle_l">
						<apply>true</apply>
						<weight>100</weight>
						<value_type>default_value</value_type>
					</IKCoordinateTask>
					<IKCoordinateTask name="arm_flex_r">
						<apply>true</apply>
						<weight>1</weight>
						<value_type>default_value</value_type>
					</IKCoordinateTask>
					<IKCoordinateTask name="arm_flex_l">
						<apply>true</apply>
						<weight>1</weight>
						<value_type>default_value</value_type>
					</IKCoordinateTask>
					<IKCoordinateTask name="arm_add_r">
						<apply>true</apply>
						<weight>1</weight>
						<value_type>default_value</value_type>
					</IKCoordinateTask>
					<IKCoordinateTask name="arm_add_l">
						<apply>true</apply>
						<weight>1</weight>
						<value_type>default_value</value_type>
					</IKCoordinateTask>
					<IKCoordinateTask name="arm_rot_r">
						<apply>true</apply>
						<weight>1</weight>
						<value_type>default_value</value_type>
					</IKCoordinateTask>
					<IKCoordinateTask name="arm_rot_l">
						<apply>true</apply>
						<weight>1</weight>
						<value_type>default_value</value_type>
					</IKCoordinateTask>
					<IKCoordinateTask name="elbow_flex_r">
						<apply>true</apply>
						<weight>1</weight>
						<value_type>default_value</value_type>
					</IKCoordinateTask>
					<IKCoordinateTask name="elbow_flex_l">
						<apply>true</apply>
						<weight>1</weight>
						<value_type>default_value</value_type>
					</IKCoordinateTask>
					<IKCoordinateTask name="pro_sup_r">
						<apply>true</apply>
						<weight>1</weight>
						<value_type>default_value</value_type>
					</IKCoordinateTask>
					<IKCoordinateTask name="pro_sup_l">
						<apply>true</apply>
						<weight>1</weight>
						<value_type>default_value</value_type>
					</IKCoordinateTask>
					<IKCoordinateTask name="wrist_flex_r">
						<apply>true</apply>
						<weight>1</weight>
						<value_type>default_value</value_type>
					</IKCoordinateTask>
					<IKCoordinateTask name="wrist_flex_l">
						<apply>true</apply>
						<weight>1</weight>
						<value_type>default_value</value_type>
					</IKCoordinateTask>
					<IKCoordinateTask name="wrist_dev_r">
						<apply>true</apply>
						<weight>1</weight>
						<value_type>default_value</value_type>
					</IKCoordinateTask>
					<IKCoordinateTask name="wrist_dev_l">
						<apply>true</apply>
						<weight>1</weight>
						<value_type>default_value</value_type>
					</IKCoordinateTask>
				</objects>
			</IKTaskSet>
			<marker_file>static_walk_1.trc</marker_file>
			<time_range> 1 1.5</time_range>
			<output_motion_file>rajagopal_static_output.mot</output_motion_file>
			<output_model_file>rajagopal_scaled.osim</output_model_file>
			<max_marker_movement>-1</max_marker_movement>
		</MarkerPlacer>
	</ScaleTool>
</OpenSimDocument>
