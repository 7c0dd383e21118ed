<!-- A two-layer shelf ("the cabinet shelf", after LIBERO's wooden two-layer shelf): 0.22 deep,
     0.30 wide, open to the front (+x); a bottom compartment under the shelf board, the shelf board
     at 0.21 m and the top at 0.42 m. Things go under and on the shelf from the front, on top from
     above. Goes inside <body name="shelf" pos=...>. -->
<mujocoinclude>
  <geom class="fixture" size="0.11 0.15 0.005" pos="0 0 0.005" material="wood"/>
  <geom class="fixture" size="0.11 0.15 0.006" pos="0 0 0.21" material="wood"/>
  <geom name="shelf_top" class="fixture" size="0.11 0.15 0.006" pos="0 0 0.42" material="wood"/>
  <geom class="fixture" size="0.11 0.006 0.21" pos="0 0.144 0.21" material="wood"/>
  <geom class="fixture" size="0.11 0.006 0.21" pos="0 -0.144 0.21" material="wood"/>
  <geom class="fixture" size="0.006 0.138 0.21" pos="-0.104 0 0.21" material="wood"/>
  <site name="shelf_bottom_region" class="region" pos="0.005 0 0.07" size="0.09 0.12 0.06"/>
  <site name="shelf_middle_side" class="region" pos="0.005 0 0.211" size="0.09 0.12 0.005"/>
  <site name="shelf_top_side" class="region" pos="0 0 0.421" size="0.09 0.12 0.005"/>
</mujocoinclude>
