<edges>
    <edge id="WE" from="W" to="E" numLanes="1" speed="8.33" width="3.2" sidewalkWidth="2" allow="passenger bicycle custom1"/>
    <edge id="EW" from="E" to="W" numLanes="1" speed="8.33" width="3.2" sidewalkWidth="2" allow="passenger bicycle custom1"/>
</edges>
