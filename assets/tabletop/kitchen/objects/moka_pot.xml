<!-- moka_pot: a moka pot: an octagonal pot with a lid knob and a spout (drawn), colliding as a box. A movable object with its origin at the bottom centre; its initial pose comes
     from the task's placement (the pose here is only parked). Goes inside <worldbody>. -->
<mujocoinclude>
  <body name="moka_pot" pos="5.3 2.0 0.5">
    <freejoint name="moka_pot"/>
    <geom class="visual" type="cylinder" size="0.03 0.045" pos="0 0 0.045" material="moka"/>
    <geom class="visual" type="sphere" size="0.012" pos="0 0 0.094" material="moka_dark"/>
    <geom class="visual" type="box" size="0.012 0.006 0.006" pos="0.034 0 0.082" material="moka"/>
    <geom class="collision" size="0.024 0.024 0.045" pos="0 0 0.045"/>
  </body>
</mujocoinclude>
