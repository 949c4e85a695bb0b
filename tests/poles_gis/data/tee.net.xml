<?xml version="1.0" encoding="UTF-8"?>

<!-- generated on 2026-12-13T08:15:33.023170+00:00 by Eclipse SUMO netconvert 1.28.0
<netconvertConfiguration xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance" xsi:noNamespaceSchemaLocation="http://sumo.dlr.de/xsd/netconvertConfiguration.xsd">

    <input>
        <node-files value="tee.nod.xml"/>
        <edge-files value="tee.edg.xml"/>
    </input>

    <output>
        <output-file value="tee.net.xml"/>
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

    <location netOffset="0.00,150.00" convBoundary="0.00,0.00,500.00,150.00" origBoundary="0.00,-150.00,500.00,0.00" projParameter="!"/>

    <edge id=":E_0" function="internal">
        <lane id=":E_0_0" index="0" allow="passenger bicycle custom1" speed="3.65" length="4.67" width="3.20" shape="500.00,148.40 501.20,149.20 501.60,150.00 501.20,150.80 500.00,151.60"/>
    </edge>
    <edge id=":E_w0" function="walkingarea">
        <lane id=":E_w0_0" index="0" allow="pedestrian" speed="2.78" length="8.40" width="2.00" shape="500.00,153.20 500.00,155.20 500.00,144.80 500.00,146.80"/>
    </edge>
    <edge id=":M_0" function="internal">
        <lane id=":M_0_0" index="0" allow="passenger bicycle custom1" speed="8.33" length="0.10" width="3.20" shape="170.00,151.60 170.00,151.60"/>
    </edge>
    <edge id=":M_1" function="internal">
        <lane id=":M_1_0" index="0" allow="passenger bicycle custom1" speed="8.33" length="0.10" width="3.20" shape="170.00,148.40 170.00,148.40"/>
    </edge>
    <edge id=":M_w0" function="walkingarea">
        <lane id=":M_w0_0" index="0" allow="pedestrian" speed="2.78" length="0.10" width="2.00" shape="170.00,153.20 170.00,155.20 170.00,153.20"/>
    </edge>
    <edge id=":M_w1" function="walkingarea">
        <lane id=":M_w1_0" index="0" allow="pedestrian" speed="2.78" length="0.10" width="2.00" shape="170.00,146.80 170.00,144.80 170.00,146.80"/>
    </edge>
    <edge id=":S_0" function="internal">
        <lane id=":S_0_0" index="0" allow="passenger bicycle custom1" speed="3.65" length="4.67" width="3.20" shape="298.40,0.00 299.20,-1.20 300.00,-1.60 300.80,-1.20 301.60,0.00"/>
    </edge>
    <edge id=":S_w0" function="walkingarea">
        <lane id=":S_w0_0" index="0" allow="pedestrian" speed="2.78" length="8.40" width="2.00" shape="303.20,0.00 305.20,0.00 294.80,0.00 296.80,0.00"/>
    </edge>
    <edge id=":T_0" function="internal">
        <lane id=":T_0_0" index="0" allow="passenger bicycle custom1" speed="8.33" length="14.40" width="3.20" shape="307.20,151.60 292.80,151.60"/>
    </edge>
    <edge id=":T_1" function="internal">
        <lane id=":T_1_0" index="0" allow="passenger bicycle custom1" speed="8.00" length="14.19" width="3.20" shape="307.20,151.60 303.35,151.05 300.60,149.40 298.95,146.65 298.40,142.80"/>
    </edge>
    <edge id=":T_2" function="internal">
        <lane id=":T_2_0" index="0" allow="passenger bicycle custom1" speed="3.65" length="4.67" width="3.20" shape="307.20,151.60 306.00,150.80 305.60,150.00 306.00,149.20 307.20,148.40"/>
    </edge>
    <edge id=":T_3" function="internal">
        <lane id=":T_3_0" index="0" allow="passenger bicycle custom1" speed="6.51" length="9.03" width="3.20" shape="301.60,142.80 301.95,145.25 303.00,147.00 304.75,148.05 307.20,148.40"/>
    </edge>
    <edge id=":T_4" function="internal">
        <lane id=":T_4_0" index="0" allow="passenger bicycle custom1" speed="8.00" length="14.19" width="3.20" shape="301.60,142.80 301.05,146.65 299.40,149.40 296.65,151.05 292.80,151.60"/>
    </edge>
    <edge id=":T_5" function="internal">
        <lane id=":T_5_0" index="0" allow="passenger bicycle custom1" speed="3.65" length="4.67" width="3.20" shape="301.60,142.80 300.80,144.00 300.00,144.40 299.20,144.00 298.40,142.80"/>
    </edge>
    <edge id=":T_6" function="internal">
        <lane id=":T_6_0" index="0" allow="passenger bicycle custom1" speed="6.51" length="9.03" width="3.20" shape="292.80,148.40 295.25,148.05 297.00,147.00 298.05,145.25 298.40,142.80"/>
    </edge>
    <edge id=":T_7" function="internal">
        <lane id=":T_7_0" index="0" allow="passenger bicycle custom1" speed="8.33" length="14.40" width="3.20" shape="292.80,148.40 307.20,148.40"/>
    </edge>
    <edge id=":T_8" function="internal">
        <lane id=":T_8_0" index="0" allow="passenger bicycle custom1" speed="3.65" length="4.67" width="3.20" shape="292.80,148.40 294.00,149.20 294.40,150.00 294.00,150.80 292.80,151.60"/>
    </edge>
    <edge id=":T_w0" function="walkingarea">
        <lane id=":T_w0_0" index="0" allow="pedestrian" speed="2.78" length="14.40" width="2.00" shape="292.80,153.20 292.80,155.20 307.20,155.20 307.20,153.20"/>
    </edge>
    <edge id=":T_w1" function="walkingarea">
        <lane id=":T_w1_0" index="0" allow="pedestrian" speed="2.78" length="4.24" width="2.00" shape="307.20,146.80 307.20,144.80 305.20,142.80 303.20,142.80 303.31,144.02 303.64,145.02 304.20,145.80 304.98,146.36 305.98,146.69"/>
    </edge>
    <edge id=":T_w2" function="walkingarea">
        <lane id=":T_w2_0" index="0" allow="pedestrian" speed="2.78" length="4.24" width="2.00" shape="296.80,142.80 294.80,142.80 292.80,144.80 292.80,146.80 294.02,146.69 295.02,146.36 295.80,145.80 296.36,145.02 296.69,144.02"/>
    </edge>
    <edge id=":W_0" function="internal">
        <lane id=":W_0_0" index="0" allow="passenger bicycle custom1" speed="3.65" length="4.67" width="3.20" shape="0.00,151.60 -1.20,150.80 -1.60,150.00 -1.20,149.20 0.00,148.40"/>
    </edge>
    <edge id=":W_w0" function="walkingarea">
        <lane id=":W_w0_0" index="0" allow="pedestrian" speed="2.78" length="8.40" width="2.00" shape="0.00,146.80 0.00,144.80 0.00,155.20 0.00,153.20"/>
    </edge>

    <edge id="a1" from="W" to="M" priority="-1">
        <lane id="a1_0" index="0" allow="pedestrian" speed="8.33" length="170.00" width="2.00" shape="0.00,145.80 170.00,145.80"/>
        <lane id="a1_1" index="1" allow="passenger bicycle custom1" speed="8.33" length="170.00" width="3.20" shape="0.00,148.40 170.00,148.40"/>
    </edge>
    <edge id="a1_r" from="M" to="W" priority="-1">
        <lane id="a1_r_0" index="0" allow="pedestrian" speed="8.33" length="170.00" width="2.00" shape="170.00,154.20 0.00,154.20"/>
        <lane id="a1_r_1" index="1" allow="passenger bicycle custom1" speed="8.33" length="170.00" width="3.20" shape="170.00,151.60 0.00,151.60"/>
    </edge>
    <edge id="a2" from="M" to="T" priority="-1">
        <lane id="a2_0" index="0" allow="pedestrian" speed="8.33" length="122.80" width="2.00" shape="170.00,145.80 292.80,145.80"/>
        <lane id="a2_1" index="1" allow="passenger bicycle custom1" speed="8.33" length="122.80" width="3.20" shape="170.00,148.40 292.80,148.40"/>
    </edge>
    <edge id="a2_r" from="T" to="M" priority="-1">
        <lane id="a2_r_0" index="0" allow="pedestrian" speed="8.33" length="122.80" width="2.00" shape="292.80,154.20 170.00,154.20"/>
        <lane id="a2_r_1" index="1" allow="passenger bicycle custom1" speed="8.33" length="122.80" width="3.20" shape="292.80,151.60 170.00,151.60"/>
    </edge>
    <edge id="a3" from="T" to="E" priority="-1">
        <lane id="a3_0" index="0" allow="pedestrian" speed="8.33" length="192.80" width="2.00" shape="307.20,145.80 500.00,145.80"/>
        <lane id="a3_1" index="1" allow="passenger bicycle custom1" speed="8.33" length="192.80" width="3.20" shape="307.20,148.40 500.00,148.40"/>
    </edge>
    <edge id="a3_r" from="E" to="T" priority="-1">
        <lane id="a3_r_0" index="0" allow="pedestrian" speed="8.33" length="192.80" width="2.00" shape="500.00,154.20 307.20,154.20"/>
        <lane id="a3_r_1" index="1" allow="passenger bicycle custom1" speed="8.33" length="192.80" width="3.20" shape="500.00,151.60 307.20,151.60"/>
    </edge>
    <edge id="side" from="T" to="S" priority="-1">
        <lane id="side_0" index="0" allow="pedestrian" speed="8.33" length="142.80" width="2.00" shape="295.80,142.80 295.80,0.00"/>
        <lane id="side_1" index="1" allow="passenger bicycle custom1" speed="8.33" length="142.80" width="3.20" shape="298.40,142.80 298.40,0.00"/>
    </edge>
    <edge id="side_r" from="S" to="T" priority="-1">
        <lane id="side_r_0" index="0" allow="pedestrian" speed="8.33" length="142.80" width="2.00" shape="304.20,0.00 304.20,142.80"/>
        <lane id="side_r_1" index="1" allow="passenger bicycle custom1" speed="8.33" length="142.80" width="3.20" shape="301.60,0.00 301.60,142.80"/>
    </edge>

    <junction id="E" type="priority" x="500.00" y="150.00" incLanes="a3_0 a3_1" intLanes=":E_0_0" shape="500.00,150.00 500.00,144.80 500.00,150.00">
        <request index="0" response="0" foes="0" cont="0"/>
    </junction>
    <junction id="M" type="priority" x="170.00" y="150.00" incLanes="a2_r_0 a2_r_1 a1_0 a1_1" intLanes=":M_0_0 :M_1_0" shape="170.00,155.20 170.00,144.80 170.00,155.20">
        <request index="0" response="00" foes="00" cont="0"/>
        <request index="1" response="00" foes="00" cont="0"/>
    </junction>
    <junction id="S" type="priority" x="300.00" y="0.00" incLanes="side_0 side_1" intLanes=":S_0_0" shape="300.00,0.00 294.80,0.00 300.00,0.00">
        <request index="0" response="0" foes="0" cont="0"/>
    </junction>
    <junction id="T" type="right_before_left" x="300.00" y="150.00" incLanes="a3_r_0 a3_r_1 side_r_0 side_r_1 a2_0 a2_1" intLanes=":T_0_0 :T_1_0 :T_2_0 :T_3_0 :T_4_0 :T_5_0 :T_6_0 :T_7_0 :T_8_0" shape="307.20,155.20 307.20,144.80 306.09,144.58 305.70,144.30 305.42,143.91 305.26,143.41 305.20,142.80 294.80,142.80 294.58,143.91 294.30,144.30 293.91,144.58 293.41,144.74 292.80,144.80 292.80,155.20">
        <request index="0" response="000000000" foes="100010000" cont="0"/>
        <request index="1" response="011000000" foes="011110000" cont="0"/>
        <request index="2" response="010001000" foes="010001000" cont="0"/>
        <request index="3" response="000000000" foes="010000100" cont="0"/>
        <request index="4" response="000000011" foes="110000011" cont="0"/>
        <request index="5" response="001000010" foes="001000010" cont="0"/>
        <request index="6" response="000000000" foes="000100010" cont="0"/>
        <request index="7" response="000011000" foes="000011110" cont="0"/>
        <request index="8" response="000010001" foes="000010001" cont="0"/>
    </junction>
    <junction id="W" type="priority" x="0.00" y="150.00" incLanes="a1_r_0 a1_r_1" intLanes=":W_0_0" shape="0.00,150.00 0.00,155.20 0.00,150.00">
        <request index="0" response="0" foes="0" cont="0"/>
    </junction>

    <connection from="a1" to="a2" fromLane="1" toLane="1" via=":M_1_0" dir="s" state="M"/>
    <connection from="a1_r" to="a1" fromLane="1" toLane="1" via=":W_0_0" dir="t" state="M"/>
    <connection from="a2" to="side" fromLane="1" toLane="1" via=":T_6_0" dir="r" state="M"/>
    <connection from="a2" to="a3" fromLane="1" toLane="1" via=":T_7_0" dir="s" state="="/>
    <connection from="a2" to="a2_r" fromLane="1" toLane="1" via=":T_8_0" dir="t" state="="/>
    <connection from="a2_r" to="a1_r" fromLane="1" toLane="1" via=":M_0_0" dir="s" state="M"/>
    <connection from="a3" to="a3_r" fromLane="1" toLane="1" via=":E_0_0" dir="t" state="M"/>
    <connection from="a3_r" to="a2_r" fromLane="1" toLane="1" via=":T_0_0" dir="s" state="M"/>
    <connection from="a3_r" to="side" fromLane="1" toLane="1" via=":T_1_0" dir="l" state="="/>
    <connection from="a3_r" to="a3" fromLane="1" toLane="1" via=":T_2_0" dir="t" state="="/>
    <connection from="side" to="side_r" fromLane="1" toLane="1" via=":S_0_0" dir="t" state="M"/>
    <connection from="side_r" to="a3" fromLane="1" toLane="1" via=":T_3_0" dir="r" state="M"/>
    <connection from="side_r" to="a2_r" fromLane="1" toLane="1" via=":T_4_0" dir="l" state="="/>
    <connection from="side_r" to="side" fromLane="1" toLane="1" via=":T_5_0" dir="t" state="="/>

    <connection from=":E_0" to="a3_r" fromLane="0" toLane="1" dir="t" state="M"/>
    <connection from=":M_0" to="a1_r" fromLane="0" toLane="1" dir="s" state="M"/>
    <connection from=":M_1" to="a2" fromLane="0" toLane="1" dir="s" state="M"/>
    <connection from=":S_0" to="side_r" fromLane="0" toLane="1" dir="t" state="M"/>
    <connection from=":T_0" to="a2_r" fromLane="0" toLane="1" dir="s" state="M"/>
    <connection from=":T_1" to="side" fromLane="0" toLane="1" dir="l" state="M"/>
    <connection from=":T_2" to="a3" fromLane="0" toLane="1" dir="t" state="M"/>
    <connection from=":T_3" to="a3" fromLane="0" toLane="1" dir="r" state="M"/>
    <connection from=":T_4" to="a2_r" fromLane="0" toLane="1" dir="l" state="M"/>
    <connection from=":T_5" to="side" fromLane="0" toLane="1" dir="t" state="M"/>
    <connection from=":T_6" to="side" fromLane="0" toLane="1" dir="r" state="M"/>
    <connection from=":T_7" to="a3" fromLane="0" toLane="1" dir="s" state="M"/>
    <connection from=":T_8" to="a2_r" fromLane="0" toLane="1" dir="t" state="M"/>
    <connection from=":W_0" to="a1" fromLane="0" toLane="1" dir="t" state="M"/>

    <connection from=":E_w0" to="a3_r" fromLane="0" toLane="0" dir="s" state="M"/>
    <connection from="a3" to=":E_w0" fromLane="0" toLane="0" dir="s" state="M"/>
    <connection from=":M_w0" to="a1_r" fromLane="0" toLane="0" dir="s" state="M"/>
    <connection from="a2_r" to=":M_w0" fromLane="0" toLane="0" dir="s" state="M"/>
    <connection from=":M_w1" to="a2" fromLane="0" toLane="0" dir="s" state="M"/>
    <connection from="a1" to=":M_w1" fromLane="0" toLane="0" dir="s" state="M"/>
    <connection from=":S_w0" to="side_r" fromLane="0" toLane="0" dir="s" state="M"/>
    <connection from="side" to=":S_w0" fromLane="0" toLane="0" dir="s" state="M"/>
    <connection from=":T_w0" to="a2_r" fromLane="0" toLane="0" dir="s" state="M"/>
    <connection from="a3_r" to=":T_w0" fromLane="0" toLane="0" dir="s" state="M"/>
    <connection from=":T_w1" to="a3" fromLane="0" toLane="0" dir="s" state="M"/>
    <connection from="side_r" to=":T_w1" fromLane="0" toLane="0" dir="s" state="M"/>
    <connection from=":T_w2" to="side" fromLane="0" toLane="0" dir="s" state="M"/>
    <connection from="a2" to=":T_w2" fromLane="0" toLane="0" dir="s" state="M"/>
    <connection from=":W_w0" to="a1" fromLane="0" toLane="0" dir="s" state="M"/>
    <connection from="a1_r" to=":W_w0" fromLane="0" toLane="0" dir="s" state="M"/>
</net>
