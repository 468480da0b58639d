<?xml version="1.0" encoding="UTF-8"?>
<!-- Source of curved_two_lane.net.xml (build: python networks/build.py): the ends of its four edges. -->
<nodes xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance" xsi:noNamespaceSchemaLocation="http://sumo.dlr.de/xsd/nodes_file.xsd">
    <node id="n0" x="0.000" y="0.000"/>
    <node id="n1" x="400.000" y="0.000"/>
    <node id="n2" x="800.000" y="400.000"/>
    <node id="n3" x="1200.000" y="800.000"/>
    <node id="n4" x="1600.000" y="800.000"/>
</nodes>
