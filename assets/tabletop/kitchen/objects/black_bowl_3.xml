<!-- black_bowl_3: a black bowl (as tabletop-goal's). A movable object with its origin at the bottom centre; its initial pose comes
     from the task's placement (the pose here is only parked). Goes inside <worldbody>. -->
<mujocoinclude>
  <body name="black_bowl_3" pos="2.6 2.0 0.5">
    <freejoint name="black_bowl_3"/>
    <geom class="object" size="0.034 0.034 0.003" pos="0 0 0.003" material="bowl"/>
    <geom class="object" size="0.003 0.0176 0.021" pos="0.0390 0.0000 0.027" euler="0 0 0.0000" material="bowl"/>
    <geom class="object" size="0.003 0.0176 0.021" pos="0.0276 0.0276 0.027" euler="0 0 0.7854" material="bowl"/>
    <geom class="object" size="0.003 0.0176 0.021" pos="0.0000 0.0390 0.027" euler="0 0 1.5708" material="bowl"/>
    <geom class="object" size="0.003 0.0176 0.021" pos="-0.0276 0.0276 0.027" euler="0 0 2.3562" material="bowl"/>
    <geom class="object" size="0.003 0.0176 0.021" pos="-0.0390 0.0000 0.027" euler="0 0 3.1416" material="bowl"/>
    <geom class="object" size="0.003 0.0176 0.021" pos="-0.0276 -0.0276 0.027" euler="0 0 3.9270" material="bowl"/>
    <geom class="object" size="0.003 0.0176 0.021" pos="-0.0000 -0.0390 0.027" euler="0 0 4.7124" material="bowl"/>
    <geom class="object" size="0.003 0.0176 0.021" pos="0.0276 -0.0276 0.027" euler="0 0 5.4978" material="bowl"/>
    <site name="black_bowl_3_support" class="region" pos="0 0 0.006" size="0.03 0.03 0.001"/>
  </body>
</mujocoinclude>
