<?xml version="1.0" encoding="UTF-8"?>


<net version="1.20" junctionCornerDetail="5" limitTurnSpeed="5.50" xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance" xsi:noNamespaceSchemaLocation="http://sumo.dlr.de/xsd/net_file.xsd">

    <location netOffset="0.00,0.00" convBoundary="0.00,0.00,100.00,60.00" origBoundary="0.00,0.00,100.00,60.00" projParameter="!"/>

    <edge id="a2b" from="A" to="B" priority="-1">
        <lane id="a2b_0" index="0" allow="passenger custom1" speed="8.33" length="100.00" shape="0.00,-1.60 100.00,-1.60"/>
    </edge>
    <edge id="c2d" from="C" to="D" priority="-1">
        <lane id="c2d_0" index="0" allow="passenger custom1" speed="8.33" length="100.00" shape="0.00,58.40 100.00,58.40"/>
    </edge>

    <junction id="A" type="dead_end" x="0.00" y="0.00" incLanes="" intLanes="" shape="0.00,0.00 0.00,-3.20"/>
    <junction id="B" type="dead_end" x="100.00" y="0.00" incLanes="a2b_0" intLanes="" shape="100.00,-3.20 100.00,0.00"/>
    <junction id="C" type="dead_end" x="0.00" y="60.00" incLanes="" intLanes="" shape="0.00,60.00 0.00,56.80"/>
    <junction id="D" type="dead_end" x="100.00" y="60.00" incLanes="c2d_0" intLanes="" shape="100.00,56.80 100.00,60.00"/>

</net>
