<mujoco model="undeclared">
  <worldbody/>
</mujoco>
