      <!-- What the camera sees (render model only): a coloured disc with a white centre mark. -->
      <geom name="robot${i}_body" class="visual" type="cylinder" size="${radius} ${half_height}"
            pos="0 0 ${body_z}" rgba="${rgba}"/>
      <geom name="robot${i}_top" class="visual" type="cylinder" size="${top_radius} 0.002"
            pos="0 0 ${top_z}" rgba="1 1 1 0.85"/>
