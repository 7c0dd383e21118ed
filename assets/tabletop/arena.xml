<!-- Floor, light and the fixed agentview camera (each scene adds its table, top at z = 0.8, with its regions). Goes inside <worldbody>. -->
<mujocoinclude>
  <light name="sun" directional="true" pos="0.3 0.2 3" dir="-0.2 -0.1 -1" diffuse="0.4 0.4 0.4"
         specular="0.1 0.1 0.1" castshadow="true"/>
  <geom name="floor" type="plane" size="3 3 0.1" material="floor" class="visual"/>
  <!-- walls behind and beside the table: a plain background for the cameras (drawn only) -->
  <geom name="back_wall" class="visual" size="0.02 2.5 1.2" pos="-1.3 0 1.2" material="wall"/>
  <geom name="left_wall" class="visual" size="2.5 0.02 1.2" pos="0 1.6 1.2" material="wall"/>
  <geom name="right_wall" class="visual" size="2.5 0.02 1.2" pos="0 -1.6 1.2" material="wall"/>
  <!-- faces the workspace from the +x side, like LIBERO's agentview faces the robot -->
  <camera name="agentview" pos="0.66 0.04 1.40" xyaxes="0.013 1 0 -0.597 0.008 0.802" fovy="52"/>
</mujocoinclude>
