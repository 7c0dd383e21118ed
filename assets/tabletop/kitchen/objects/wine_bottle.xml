<!-- wine_bottle: a wine bottle (as tabletop-goal's). A movable object with its origin at the bottom centre; its initial pose comes
     from the task's placement (the pose here is only parked). Goes inside <worldbody>. -->
<mujocoinclude>
  <body name="wine_bottle" pos="3.5 2.0 0.5">
    <freejoint name="wine_bottle"/>
    <geom class="visual" type="cylinder" size="0.033 0.06" pos="0 0 0.06" material="bottle"/>
    <geom class="visual" type="cylinder" size="0.013 0.025" pos="0 0 0.145" material="bottle"/>
    <geom class="collision" size="0.027 0.027 0.06" pos="0 0 0.06"/>
    <geom class="collision" size="0.0095 0.0095 0.025" pos="0 0 0.145"/>
  </body>
</mujocoinclude>
