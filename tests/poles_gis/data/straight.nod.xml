<nodes>
    <node id="W" x="0.00" y="0.00"/>
    <node id="E" x="500.00" y="0.00"/>
</nodes>
