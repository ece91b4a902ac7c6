<mujoco model="tabletop">
  <!-- A declaration-only copy of the tabletop scene, for the task-language tests. -->
  <custom>
    <text name="arms_bt:arms" data="left right"/>
    <text name="arms_bt:objects" data="table tray block"/>
    <text name="arms_bt:movable" data="block"/>
    <!-- what each object is for (the block is movable by the line above) -->
    <text name="arms_bt:role:table" data="surface"/>
    <text name="arms_bt:role:tray" data="surface"/>
    <numeric name="arms_bt:seed_range:block" data="0.35 0.55 -0.15 0.15 -3.14159 3.14159"/>
  </custom>
</mujoco>
