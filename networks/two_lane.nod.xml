<?xml version="1.0" encoding="UTF-8"?>
<!-- Source of two_lane.net.xml (build: python networks/build.py): the two ends of the road. -->
<nodes xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance" xsi:noNamespaceSchemaLocation="http://sumo.dlr.de/xsd/nodes_file.xsd">
    <node id="start" x="0.0" y="0.0"/>
    <node id="end" x="3000.0" y="0.0"/>
</nodes>
