<edges>
    <edge id="a1" from="W" to="M" numLanes="1" speed="8.33" width="3.2" sidewalkWidth="2" allow="passenger bicycle custom1"/>
    <edge id="a1_r" from="M" to="W" numLanes="1" speed="8.33" width="3.2" sidewalkWidth="2" allow="passenger bicycle custom1"/>
    <edge id="a2" from="M" to="T" numLanes="1" speed="8.33" width="3.2" sidewalkWidth="2" allow="passenger bicycle custom1"/>
    <edge id="a2_r" from="T" to="M" numLanes="1" speed="8.33" width="3.2" sidewalkWidth="2" allow="passenger bicycle custom1"/>
    <edge id="a3" from="T" to="E" numLanes="1" speed="8.33" width="3.2" sidewalkWidth="2" allow="passenger bicycle custom1"/>
    <edge id="a3_r" from="E" to="T" numLanes="1" speed="8.33" width="3.2" sidewalkWidth="2" allow="passenger bicycle custom1"/>
    <edge id="side" from="T" to="S" numLanes="1" speed="8.33" width="3.2" sidewalkWidth="2" allow="passenger bicycle custom1"/>
    <edge id="side_r" from="S" to="T" numLanes="1" speed="8.33" width="3.2" sidewalkWidth="2" allow="passenger bicycle custom1"/>
</edges>
