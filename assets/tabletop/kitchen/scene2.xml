<!-- tabletop-kitchen scene 2 (after LIBERO-90's KITCHEN_SCENE2): a cabinet, three black bowls in a row from back to front and a plate. Table top at
     z = 0.8; +x faces the agentview camera; fixtures open toward +x. Object bodies have their origin
     at the bottom centre. Sites of class "region" are predicate and placement regions (box
     half-sizes; not drawn): world sites 5 mm below the table top with half-height 5 mm. -->
<mujoco model="tabletop-kitchen-scene2">
  <include file="../common.xml"/>
  <include file="kitchen_common.xml"/>
  <worldbody>
    <include file="../arena.xml"/>
    <include file="table.xml"/>
    <site name="black_bowl_init_region" class="region" pos="0.07 -0.16 0.795" size="0.012 0.015 0.005"/>
    <site name="black_bowl_2_init_region" class="region" pos="0.2 -0.16 0.795" size="0.012 0.015 0.005"/>
    <site name="black_bowl_3_init_region" class="region" pos="-0.06 -0.16 0.795" size="0.012 0.015 0.005"/>
    <site name="plate_init_region" class="region" pos="0.14 0.12 0.795" size="0.02 0.02 0.005"/>
    <body name="cabinet" pos="-0.3 0.28 0.8">
      <include file="cabinet.xml"/>
    </body>
    <include file="objects/black_bowl.xml"/>
    <include file="objects/black_bowl_2.xml"/>
    <include file="objects/black_bowl_3.xml"/>
    <include file="objects/plate.xml"/>
    <include file="../gripper.xml"/>
  </worldbody>
  <include file="../gripper_control.xml"/>
</mujoco>
