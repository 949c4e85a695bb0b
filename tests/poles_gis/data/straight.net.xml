<?xml version="1.0" encoding="UTF-8"?>

<!-- generated on 2026-12-13T08:15:32.720802+00:00 by Eclipse SUMO netconvert 1.28.0
<netconvertConfiguration xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance" xsi:noNamespaceSchemaLocation="http://sumo.dlr.de/xsd/netconvertConfiguration.xsd">

    <input>
        <node-files value="straight.nod.xml"/>
        <edge-files value="straight.edg.xml"/>
    </input>

    <output>
        <output-file value="straight.net.xml"/>
    </output>

    <pedestrian>
        <walkingareas value="true"/>
    </pedestrian>

    <report>
        <no-warnings value="true"/>
    </report>

</netconvertConfiguration>
-->

<net version="1.20" junctionCornerDetail="5" walkingareas="true" limitTurnSpeed="5.50" xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance" xsi:noNamespaceSchemaLocation="http://sumo.dlr.de/xsd/net_file.xsd">

    <location netOffset="0.00,0.00" convBoundary="0.00,0.00,500.00,0.00" origBoundary="0.00,0.00,500.00,0.00" projParameter="!"/>

    <edge id=":E_0" function="internal">
        <lane id=":E_0_0" index="0" allow="passenger bicycle custom1" speed="3.65" length="4.67" width="3.20" shape="500.00,-1.60 501.20,-0.80 501.60,0.00 501.20,0.80 500.00,1.60"/>
    </edge>
    <edge id=":E_w0" function="walkingarea">
        <lane id=":E_w0_0" index="0" allow="pedestrian" speed="2.78" length="8.40" width="2.00" shape="500.00,3.20 500.00,5.20 500.00,-5.20 500.00,-3.20"/>
    </edge>
    <edge id=":W_0" function="internal">
        <lane id=":W_0_0" index="0" allow="passenger bicycle custom1" speed="3.65" length="4.67" width="3.20" shape="0.00,1.60 -1.20,0.80 -1.60,0.00 -1.20,-0.80 0.00,-1.60"/>
    </edge>
    <edge id=":W_w0" function="walkingarea">
        <lane id=":W_w0_0" index="0" allow="pedestrian" speed="2.78" length="8.40" width="2.00" shape="0.00,-3.20 0.00,-5.20 0.00,5.20 0.00,3.20"/>
    </edge>

    <edge id="EW" from="E" to="W" priority="-1">
        <lane id="EW_0" index="0" allow="pedestrian" speed="8.33" length="500.00" width="2.00" shape="500.00,4.20 0.00,4.20"/>
        <lane id="EW_1" index="1" allow="passenger bicycle custom1" speed="8.33" length="500.00" width="3.20" shape="500.00,1.60 0.00,1.60"/>
    </edge>
    <edge id="WE" from="W" to="E" priority="-1">
        <lane id="WE_0" index="0" allow="pedestrian" speed="8.33" length="500.00" width="2.00" shape="0.00,-4.20 500.00,-4.20"/>
        <lane id="WE_1" index="1" allow="passenger bicycle custom1" speed="8.33" length="500.00" width="3.20" shape="0.00,-1.60 500.00,-1.60"/>
    </edge>

    <junction id="E" type="priority" x="500.00" y="0.00" incLanes="WE_0 WE_1" intLanes=":E_0_0" shape="500.00,0.00 500.00,-5.20 500.00,0.00">
        <request index="0" response="0" foes="0" cont="0"/>
    </junction>
    <junction id="W" type="priority" x="0.00" y="0.00" incLanes="EW_0 EW_1" intLanes=":W_0_0" shape="0.00,0.00 0.00,5.20 0.00,0.00">
        <request index="0" response="0" foes="0" cont="0"/>
    </junction>

    <connection from="EW" to="WE" fromLane="1" toLane="1" via=":W_0_0" dir="t" state="M"/>
    <connection from="WE" to="EW" fromLane="1" toLane="1" via=":E_0_0" dir="t" state="M"/>

    <connection from=":E_0" to="EW" fromLane="0" toLane="1" dir="t" state="M"/>
    <connection from=":W_0" to="WE" fromLane="0" toLane="1" dir="t" state="M"/>

    <connection from=":E_w0" to="EW" fromLane="0" toLane="0" dir="s" state="M"/>
    <connection from="WE" to=":E_w0" fromLane="0" toLane="0" dir="s" state="M"/>
    <connection from=":W_w0" to="WE" fromLane="0" toLane="0" dir="s" state="M"/>
    <connection from="EW" to=":W_w0" fromLane="0" toLane="0" dir="s" state="M"/>
</net>
