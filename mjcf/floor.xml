    <!-- Floor for looks only (render model): contype/conaffinity 0, no friction ever pulls a robot. -->
    <geom name="floor" type="plane" pos="${center_x} ${center_y} 0" size="${floor_hx} ${floor_hy} 0.1"
          material="floor" contype="0" conaffinity="0"/>
