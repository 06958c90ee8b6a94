<?xml version="1.0" encoding="UTF-8" ?>
<OpenSimDocument Version="40000">
	<MarkerSet name="rajagopal_static_markers">
		<objects>
			<Marker name="R.Shoulder">
				<socket_parent_frame>/bodyset/torso</socket_parent_frame>
				<location>-0.0030000000000000001 0.42499999999999999 0.13</location>
				<fixed>false</fixed>
			</Marker>
			<Marker name="L.Shoulder">
				<socket_parent_frame>/bodyset/torso</socket_parent_frame>
				<location>-0.0030000000000000001 0.42499999999999999 -0.13</location>
				<fixed>false</fixed>
			</Marker>
			<Marker name="R.Elbow">
				<socket_parent_frame>/bodyset/humerus_r</socket_parent_frame>
				<location>0.014999999999999999 -0.28000000000000003 0.040000000000000001</location>
				<fixed>false</fixed>
			</Marker>
			<Marker name="R.MElbow">
				<socket_parent_frame>/bodyset/humerus_r</socket_parent_frame>
				<location>0.0022499999999999998 -0.28599999999999998 -0.045999999999999999</location>
				<fixed>false</fixed>
			</Marker>
			<Marker name="L.Elbow">
				<socket_parent_frame>/bodyset/humerus_l</socket_parent_frame>
				<location>0.014999999999999999 -0.28000000000000003 -0.040000000000000001</location>
				<fixed>false</fixed>
			</Marker>
			<Marker name="L.MElbow">
				<socket_parent_frame>/bodyset/humerus_l</socket_parent_frame>
				<location>0.00225005 -0.28599999999999998 0.045999999999999999</location>
				<fixed>false</fixed>
			</Marker>
			<Marker name="R.ASIS">
				<socket_parent_frame>/bodyset/pelvis</socket_parent_frame>
				<location>0.0095304699999999992 0.0180816 0.12846399999999999</location>
				<fixed>false</fixed>
			</Marker>
			<Marker name="L.ASIS">
				<socket_parent_frame>/bodyset/pelvis</socket_parent_frame>
				<location>0.0095304699999999992 0.0180816 -0.12846399999999999</location>
				<fixed>false</fixed>
			</Marker>
			<Marker name="R.PSIS">
				<socket_parent_frame>/bodyset/pelvis</socket_parent_frame>
				<location>-0.155 0.035000000000000003 0.044999999999999998</location>
				<fixed>false</fixed>
			</Marker>
			<Marker name="L.PSIS">
				<socket_parent_frame>/bodyset/pelvis</socket_parent_frame>
				<location>-0.155 0.035000000000000003 -0.044999999999999998</location>
				<fixed>false</fixed>
			</Marker>
			<Marker name="L_HJC">
				<socket_parent_frame>/bodyset/femur_l</socket_parent_frame>
				<location>0 0 0</location>
				<fixed>false</fixed>
			</Marker>
			<Marker name="R_HJC">
				<socket_parent_frame>/bodyset/femur_r</socket_parent_frame>
				<location>0 0 0</location>
				<fixed>false</fixed>
			</Marker>
			<Marker name="R.Knee">
				<socket_parent_frame>/bodyset/femur_r</socket_parent_frame>
				<location>0 -0.40400000000000003 0.050000000000000003</location>
				<fixed>false</fixed>
			</Marker>
			<Marker name="R.MKnee">
				<socket_parent_frame>/bodyset/femur_r</socket_parent_frame>
				<location>0 -0.40400000000000003 -0.050000000000000003</location>
				<fixed>false</fixed>
			</Marker>
			<Marker name="R.Ankle">
				<socket_parent_frame>/bodyset/tibia_r</socket_parent_frame>
				<location>-0.0050000000000000001 -0.38879999999999998 0.052999999999999999</location>
				<fixed>false</fixed>
			</Marker>
			<Marker name="R.MAnkle">
				<socket_parent_frame>/bodyset/tibia_r</socket_parent_frame>
				<location>0.0060000000000000001 -0.38879999999999998 -0.037999999999999999</location>
				<fixed>false</fixed>
			</Marker>
			<Marker name="R.Heel">
				<socket_parent_frame>/bodyset/calcn_r</socket_parent_frame>
				<location>-0.025000000000000001 0.02 -0.0050000000000000001</location>
				<fixed>false</fixed>
			</Marker>
			<Marker name="R.Toe">
				<socket_parent_frame>/bodyset/calcn_r</socket_parent_frame>
				<location>0.20499999999999999 0.029730800000000002 -0.029999999999999999</location>
				<fixed>false</fixed>
			</Marker>
			<Marker name="R.MT5">
				<socket_parent_frame>/bodyset/calcn_r</socket_parent_frame>
				<location>0.14499999999999999 0.024910000000000002 0.058999999999999997</location>
				<fixed>false</fixed>
			</Marker>
			<Marker name="L.Knee">
				<socket_parent_frame>/bodyset/femur_l</socket_parent_frame>
				<location>0 -0.40400000000000003 -0.050000000000000003</location>
				<fixed>false</fixed>
			</Marker>
			<Marker name="L.MKnee">
				<socket_parent_frame>/bodyset/femur_l</socket_parent_frame>
				<location>0 -0.40400000000000003 0.050000000000000003</location>
				<fixed>false</fixed>
			</Marker>
			<Marker name="L.Ankle">
				<socket_parent_frame>/bodyset/tibia_l</socket_parent_frame>
				<location>-0.0050000000000000001 -0.38879999999999998 -0.052999999999999999</location>
				<fixed>false</fixed>
			</Marker>
			<Marker name="L.MAnkle">
				<socket_parent_frame>/bodyset/tibia_l</socket_parent_frame>
				<location>0.0060000000000000001 -0.38879999999999998 0.037999999999999999</location>
				<fixed>false</fixed>
			</Marker>
			<Marker name="L.Heel">
				<socket_parent_frame>/bodyset/calcn_l</socket_parent_frame>
				<location>-0.025000000000000001 0.02 0.0050000000000000001</location>
				<fixed>false</fixed>
			</Marker>
			<Marker name="L.Toe">
				<socket_parent_frame>/bodyset/calcn_l</socket_parent_frame>
				<location>0.20499999999999999 0.029729999999999999 0.029999999999999999</location>
				<fixed>false</fixed>
			</Marker>
			<Marker name="L.MT5">
				<socket_parent_frame>/bodyset/calcn_l</socket_parent_frame>
				<location>0.14499999999999999 0.024909000000000001 -0.058999999999999997</location>
				<fixed>false</fixed>
			</Marker>
		</objects>
	</MarkerSet>
</OpenSimDocument>
