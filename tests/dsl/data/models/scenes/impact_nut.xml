<mujoco model="impact_nut">
  <!-- Declaration-only scene whose declaration comes from an included file. -->
  <include file="parts/impact_nut_declaration.xml"/>
</mujoco>
