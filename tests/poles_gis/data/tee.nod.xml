<nodes>
    <node id="W" x="0.00" y="0.00"/>
    <node id="M" x="170.00" y="0.00"/>
    <node id="T" x="300.00" y="0.00"/>
    <node id="E" x="500.00" y="0.00"/>
    <node id="S" x="300.00" y="-150.00"/>
</nodes>
