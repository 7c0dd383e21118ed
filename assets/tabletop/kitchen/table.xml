<!-- The kitchen table (as the other scenes': drawn as a box, colliding as a plane at its top,
     z = 0.8) and the materials of the kitchen scenes. Goes inside <worldbody>. -->
<mujocoinclude>
  <body name="table" pos="0 0 0.4">
    <inertial pos="0 0 0" mass="40" diaginertia="4 4 4"/>
    <geom name="table" class="visual" size="0.5 0.6 0.4" material="table"/>
  </body>
  <geom name="table_top" class="fixture" type="plane" size="0.5 0.6 0.01" pos="0 0 0.8" group="3"/>
</mujocoinclude>
