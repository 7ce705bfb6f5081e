    <geom name="obstacle${i}" class="obstacle" type="box" pos="${x} ${y} ${half_height}"
          size="${hx} ${hy} ${half_height}" euler="0 0 ${yaw}"/>
