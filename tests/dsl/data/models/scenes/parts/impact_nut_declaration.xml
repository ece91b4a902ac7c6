<mujoco>
  <custom>
    <text name="arms_bt:arms" data="left right"/>
    <text name="arms_bt:objects" data="table impact nut bolt"/>
    <text name="arms_bt:movable" data="impact"/>
    <text name="arms_bt:role:table" data="surface"/>
    <text name="arms_bt:role:impact" data="tool"/>
    <text name="arms_bt:role:nut" data="nut"/>
    <text name="arms_bt:role:bolt" data="fixture"/>
    <numeric name="arms_bt:seed_range:impact" data="0.3 0.5 -0.2 0.0 -1.57 1.57"/>
  </custom>
</mujoco>
