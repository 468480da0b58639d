<?xml version="1.0" encoding="UTF-8"?>
<!-- Source of three_lane.net.xml (build: python networks/build.py): the ends of its three edges. -->
<nodes xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance" xsi:noNamespaceSchemaLocation="http://sumo.dlr.de/xsd/nodes_file.xsd">
    <node id="m0" x="0.000" y="0.000"/>
    <node id="m1" x="1000.000" y="0.000"/>
    <node id="m2" x="1513.030" y="90.461"/>
    <node id="m3" x="2452.723" y="432.481"/>
</nodes>
