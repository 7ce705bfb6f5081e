    <body name="robot${i}" pos="0 0 ${radius}">
      <!-- A disc robot: uniform cylinder inertia; it cannot rotate, only slide in x and y. -->
      <inertial pos="0 0 0" mass="${mass}" diaginertia="${ixx} ${ixx} ${izz}"/>
      <joint name="robot${i}_x" type="slide" axis="1 0 0" pos="0 0 0" ref="0"/>
      <joint name="robot${i}_y" type="slide" axis="0 1 0" pos="0 0 0" ref="0"/>
      <geom name="robot${i}" class="robot" size="${radius}"/>
${visual}    </body>
