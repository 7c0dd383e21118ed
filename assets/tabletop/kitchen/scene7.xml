<!-- tabletop-kitchen scene 7 (after LIBERO-90's KITCHEN_SCENE7): a microwave (its door closed), a white bowl and a plate. Table top at
     z = 0.8; +x faces the agentview camera; fixtures open toward +x. Object bodies have their origin
     at the bottom centre. Sites of class "region" are predicate and placement regions (box
     half-sizes; not drawn): world sites 5 mm below the table top with half-height 5 mm. -->
<mujoco model="tabletop-kitchen-scene7">
  <include file="../common.xml"/>
  <include file="kitchen_common.xml"/>
  <worldbody>
    <include file="../arena.xml"/>
    <include file="table.xml"/>
    <site name="white_bowl_init_region" class="region" pos="0.05 -0.3 0.795" size="0.025 0.025 0.005"/>
    <site name="plate_init_region" class="region" pos="0.16 -0.12 0.795" size="0.02 0.02 0.005"/>
    <site name="plate_right_region" class="region" pos="0.16 0.02 0.795" size="0.04 0.035 0.005"/>
    <body name="microwave" pos="-0.28 0.25 0.8">
      <include file="microwave.xml"/>
    </body>
    <include file="objects/white_bowl.xml"/>
    <include file="objects/plate.xml"/>
    <include file="../gripper.xml"/>
  </worldbody>
  <include file="../gripper_control.xml"/>
</mujoco>
