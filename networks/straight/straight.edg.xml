<?xml version="1.0" encoding="UTF-8"?>
<!--
    straight edges: road (A -> B, eastbound) and road_r (B -> A, westbound).
    Lane 0 = sidewalk (2.0 m, pedestrian), lane 1 = driving lane (3.2 m, 13.89 m/s).
    Lane centres: road_1 at y=-1.6, road_0 at y=-4.2, road_r_1 at y=+1.6, road_r_0 at y=+4.2.
-->
<edges>
    <edge id="road" from="A" to="B" priority="3" numLanes="1" speed="13.89" width="3.20" sidewalkWidth="2.0" allow="passenger bicycle delivery bus custom1"/>
    <edge id="road_r" from="B" to="A" priority="3" numLanes="1" speed="13.89" width="3.20" sidewalkWidth="2.0" allow="passenger bicycle delivery bus custom1"/>
</edges>
