    <geom name="goal${i}" class="visual" type="cylinder" pos="${x} ${y} 0.002" size="${radius} 0.001"
          rgba="${rgba}"/>
    <geom name="goal${i}_dot" class="visual" type="cylinder" pos="${x} ${y} 0.004" size="${dot} 0.001"
          rgba="${rgba_dot}"/>
