<!-- tabletop-kitchen scene 6 (after LIBERO-90's KITCHEN_SCENE6): a microwave (its door open), a white mug and a yellow and white mug. Table top at
     z = 0.8; +x faces the agentview camera; fixtures open toward +x. Object bodies have their origin
     at the bottom centre. Sites of class "region" are predicate and placement regions (box
     half-sizes; not drawn): world sites 5 mm below the table top with half-height 5 mm. -->
<mujoco model="tabletop-kitchen-scene6">
  <include file="../common.xml"/>
  <include file="kitchen_common.xml"/>
  <worldbody>
    <include file="../arena.xml"/>
    <include file="table.xml"/>
    <site name="white_mug_init_region" class="region" pos="0.0 -0.22 0.795" size="0.015 0.015 0.005"/>
    <site name="yellow_white_mug_init_region" class="region" pos="0.2 -0.3 0.795" size="0.02 0.02 0.005"/>
    <site name="white_mug_front_region" class="region" pos="0.14 -0.22 0.795" size="0.04 0.04 0.005"/>
    <body name="microwave" pos="-0.28 0.25 0.8">
      <include file="microwave.xml"/>
    </body>
    <include file="objects/white_mug.xml"/>
    <include file="objects/yellow_white_mug.xml"/>
    <include file="../gripper.xml"/>
  </worldbody>
  <include file="../gripper_control.xml"/>
</mujoco>
