<!-- A flat stove: a base, one burner (drawn red when on; env.cc) wide enough for two pots, and a
     knob on a vertical hinge (as tabletop-goal's, its cook region larger). Goes inside
     <body name="stove" pos=...>. -->
<mujocoinclude>
  <geom name="stove_base" class="fixture" size="0.13 0.13 0.015" pos="0 0 0.015" material="stove"/>
  <geom name="stove_burner" class="visual" type="cylinder" size="0.09 0.004" pos="-0.02 0 0.034"
        rgba="0.38 0.38 0.4 1"/>
  <geom class="collision" size="0.075 0.075 0.004" pos="-0.02 0 0.034"/>
  <site name="stove_cook_region" class="region" pos="-0.02 0 0.033" size="0.06 0.06 0.005"/>
  <body name="stove_knob" pos="0.095 -0.095 0.03">
    <joint name="stove_knob" type="hinge" axis="0 0 1" limited="true" range="0 1.6" damping="0.02"
           frictionloss="0.01" armature="0.001"/>
    <geom class="visual" type="cylinder" size="0.018 0.006" pos="0 0 0.006" material="metal"/>
    <geom name="stove_knob_bar" class="moving_fixture" size="0.022 0.007 0.012" pos="0 0 0.024"
          rgba="0.92 0.92 0.92 1"/>
  </body>
</mujocoinclude>
