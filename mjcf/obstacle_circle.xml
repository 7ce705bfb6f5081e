    <geom name="obstacle${i}" class="obstacle" type="cylinder" pos="${x} ${y} ${half_height}"
          size="${radius} ${half_height}"/>
