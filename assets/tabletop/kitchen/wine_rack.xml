<!-- A wine rack: a stand with four posts; the bottle stands between them (as tabletop-goal's).
     Goes inside <body name="wine_rack" pos=...>. -->
<mujocoinclude>
  <geom class="fixture" size="0.07 0.07 0.02" pos="0 0 0.02" material="wood"/>
  <geom class="fixture" size="0.006 0.006 0.05" pos="0.052 0.052 0.09" material="wood"/>
  <geom class="fixture" size="0.006 0.006 0.05" pos="-0.052 0.052 0.09" material="wood"/>
  <geom class="fixture" size="0.006 0.006 0.05" pos="0.052 -0.052 0.09" material="wood"/>
  <geom class="fixture" size="0.006 0.006 0.05" pos="-0.052 -0.052 0.09" material="wood"/>
  <site name="wine_rack_top_region" class="region" pos="0 0 0.035" size="0.025 0.025 0.005"/>
</mujocoinclude>
