<!-- A cabinet with three sliding drawers (top, middle, bottom; as tabletop-goal's, but drawers that
     slide out further, 0..0.20 m along +x, and handles that stick out 3.5 cm instead of 5, so that a
     bowl fits into an open bottom drawer below the other drawers' handles): 0.24 deep, 0.30 wide,
     0.33 tall. Handles are fins, staggered in y so the gripper can reach a lower one past an upper one,
     grasped at their tip (the sites *_handle_grasp), where the goal scene's longer ones are grasped
     at their centre. Goes inside <body name="cabinet" pos=...>
     (the body's origin at the bottom centre, on the table). -->
<mujocoinclude>
  <geom class="fixture" size="0.12 0.15 0.005" pos="0 0 0.005" material="wood"/>
  <geom name="cabinet_top" class="fixture" size="0.12 0.15 0.005" pos="0 0 0.325" material="wood"/>
  <geom class="fixture" size="0.12 0.005 0.16" pos="0 0.145 0.165" material="wood"/>
  <geom class="fixture" size="0.12 0.005 0.16" pos="0 -0.145 0.165" material="wood"/>
  <geom class="fixture" size="0.005 0.14 0.16" pos="-0.115 0 0.165" material="wood"/>
  <geom class="fixture" size="0.115 0.14 0.003" pos="0 0 0.113" material="wood"/>
  <geom class="fixture" size="0.115 0.14 0.003" pos="0 0 0.219" material="wood"/>
  <site name="cabinet_top_side" class="region" pos="0 0 0.325" size="0.10 0.12 0.005"/>
  <body name="cabinet_bottom_drawer" pos="0 0 0.012">
    <joint name="cabinet_bottom_drawer" type="slide" axis="1 0 0" limited="true" range="0 0.2"
           damping="3" frictionloss="0.3" armature="0.05"/>
    <geom class="moving_fixture" size="0.005 0.138 0.046" pos="0.115 0 0.047" material="wood_light"/>
    <geom class="moving_fixture" size="0.108 0.128 0.004" pos="0.002 0 0.004" material="wood_light"/>
    <geom class="moving_fixture" size="0.108 0.004 0.03" pos="0.002 0.124 0.034" material="wood_light"/>
    <geom class="moving_fixture" size="0.108 0.004 0.03" pos="0.002 -0.124 0.034" material="wood_light"/>
    <geom class="moving_fixture" size="0.004 0.12 0.03" pos="-0.106 0 0.034" material="wood_light"/>
    <geom name="cabinet_bottom_drawer_handle" class="moving_fixture" size="0.0175 0.006 0.015"
          pos="0.1375 0.09 0.047" material="metal"/>
    <site name="cabinet_bottom_drawer_handle_grasp" pos="0.145 0.09 0.047" size="0.003" group="4"/>
    <site name="cabinet_bottom_region" class="region" pos="0 0 0.038" size="0.10 0.12 0.03"/>
  </body>
  <body name="cabinet_middle_drawer" pos="0 0 0.118">
    <joint name="cabinet_middle_drawer" type="slide" axis="1 0 0" limited="true" range="0 0.2"
           damping="3" frictionloss="0.3" armature="0.05"/>
    <geom class="moving_fixture" size="0.005 0.138 0.046" pos="0.115 0 0.047" material="wood_light"/>
    <geom class="moving_fixture" size="0.108 0.128 0.004" pos="0.002 0 0.004" material="wood_light"/>
    <geom class="moving_fixture" size="0.108 0.004 0.03" pos="0.002 0.124 0.034" material="wood_light"/>
    <geom class="moving_fixture" size="0.108 0.004 0.03" pos="0.002 -0.124 0.034" material="wood_light"/>
    <geom class="moving_fixture" size="0.004 0.12 0.03" pos="-0.106 0 0.034" material="wood_light"/>
    <geom name="cabinet_middle_drawer_handle" class="moving_fixture" size="0.0175 0.006 0.015"
          pos="0.1375 0 0.047" material="metal"/>
    <site name="cabinet_middle_drawer_handle_grasp" pos="0.145 0 0.047" size="0.003" group="4"/>
    <site name="cabinet_middle_region" class="region" pos="0 0 0.038" size="0.10 0.12 0.03"/>
  </body>
  <body name="cabinet_top_drawer" pos="0 0 0.224">
    <joint name="cabinet_top_drawer" type="slide" axis="1 0 0" limited="true" range="0 0.2"
           damping="3" frictionloss="0.3" armature="0.05"/>
    <geom class="moving_fixture" size="0.005 0.138 0.046" pos="0.115 0 0.047" material="wood_light"/>
    <geom class="moving_fixture" size="0.108 0.128 0.004" pos="0.002 0 0.004" material="wood_light"/>
    <geom class="moving_fixture" size="0.108 0.004 0.03" pos="0.002 0.124 0.034" material="wood_light"/>
    <geom class="moving_fixture" size="0.108 0.004 0.03" pos="0.002 -0.124 0.034" material="wood_light"/>
    <geom class="moving_fixture" size="0.004 0.12 0.03" pos="-0.106 0 0.034" material="wood_light"/>
    <geom name="cabinet_top_drawer_handle" class="moving_fixture" size="0.0175 0.006 0.015"
          pos="0.1375 -0.09 0.047" material="metal"/>
    <site name="cabinet_top_drawer_handle_grasp" pos="0.145 -0.09 0.047" size="0.003" group="4"/>
    <site name="cabinet_top_region" class="region" pos="0 0 0.038" size="0.10 0.12 0.03"/>
  </body>
</mujocoinclude>
