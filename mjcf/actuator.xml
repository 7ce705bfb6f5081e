    <motor name="robot${i}_fx" joint="robot${i}_x" gear="1"/>
    <motor name="robot${i}_fy" joint="robot${i}_y" gear="1"/>
