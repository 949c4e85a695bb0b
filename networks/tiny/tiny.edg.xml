<?xml version="1.0" encoding="UTF-8"?>
<!--
    tiny edges. Road edges: lane 0 = sidewalk (pedestrian), lane 1 = driving lane.
    The zone edge has a single shared lane zone_0 (pedestrian + custom1), no sidewalk.
    All edges are straight (no shape): from-node to to-node.
-->
<edges>
    <!-- straight east-west main road through the crossroads C (50 km/h) -->
    <edge id="w2c" from="W" to="C" priority="3" numLanes="1" speed="13.89" width="3.20" sidewalkWidth="2.0" allow="passenger bicycle delivery bus custom1"/>
    <edge id="c2w" from="C" to="W" priority="3" numLanes="1" speed="13.89" width="3.20" sidewalkWidth="2.0" allow="passenger bicycle delivery bus custom1"/>
    <edge id="c2e" from="C" to="E" priority="3" numLanes="1" speed="13.89" width="3.20" sidewalkWidth="2.0" allow="passenger bicycle delivery bus custom1"/>
    <edge id="e2c" from="E" to="C" priority="3" numLanes="1" speed="13.89" width="3.20" sidewalkWidth="2.0" allow="passenger bicycle delivery bus custom1"/>
    <edge id="e2x" from="E" to="X" priority="3" numLanes="1" speed="13.89" width="3.20" sidewalkWidth="2.0" allow="passenger bicycle delivery bus custom1"/>
    <edge id="x2e" from="X" to="E" priority="3" numLanes="1" speed="13.89" width="3.20" sidewalkWidth="2.0" allow="passenger bicycle delivery bus custom1"/>

    <!-- north and south arms (30 km/h) -->
    <edge id="c2n" from="C" to="N" priority="2" numLanes="1" speed="8.33" width="3.00" sidewalkWidth="2.0" allow="passenger bicycle delivery bus custom1"/>
    <edge id="n2c" from="N" to="C" priority="2" numLanes="1" speed="8.33" width="3.00" sidewalkWidth="2.0" allow="passenger bicycle delivery bus custom1"/>
    <edge id="c2s" from="C" to="S" priority="2" numLanes="1" speed="8.33" width="3.00" sidewalkWidth="2.0" allow="passenger bicycle delivery bus custom1"/>
    <edge id="s2c" from="S" to="C" priority="2" numLanes="1" speed="8.33" width="3.00" sidewalkWidth="2.0" allow="passenger bicycle delivery bus custom1"/>

    <!-- one-way block (counter-clockwise loop n2p -> p2q -> q2r -> r2n -> n2p, 30 km/h) -->
    <edge id="n2p" from="N" to="P" priority="2" numLanes="1" speed="8.33" width="3.00" sidewalkWidth="2.0" allow="passenger bicycle delivery bus custom1"/>
    <edge id="p2q" from="P" to="Q" priority="2" numLanes="1" speed="8.33" width="3.00" sidewalkWidth="2.0" allow="passenger bicycle delivery bus custom1"/>
    <edge id="q2r" from="Q" to="R" priority="2" numLanes="1" speed="8.33" width="3.00" sidewalkWidth="2.0" allow="passenger bicycle delivery bus custom1"/>
    <edge id="r2n" from="R" to="N" priority="2" numLanes="1" speed="8.33" width="3.00" sidewalkWidth="2.0" allow="passenger bicycle delivery bus custom1"/>

    <!-- pedestrian zone: one-way for cybercars (E -> ZS -> ZN -> P), pedestrians walk both ways.
         e2zs and zn2p are short access streets (custom1 only, with a sidewalk) between the roads
         and the bollards; zone is the shared lane itself (15 km/h). -->
    <edge id="e2zs" from="E" to="ZS" priority="1" numLanes="1" speed="5.56" width="3.00" sidewalkWidth="2.0" allow="custom1"/>
    <edge id="zone" from="ZS" to="ZN" priority="1" numLanes="1" speed="4.17" width="3.50" allow="pedestrian custom1"/>
    <edge id="zn2p" from="ZN" to="P" priority="1" numLanes="1" speed="5.56" width="3.00" sidewalkWidth="2.0" allow="custom1"/>
</edges>
