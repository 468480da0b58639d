<?xml version="1.0" encoding="UTF-8"?>
<!-- Source of two_lane.net.xml (build: python networks/build.py): one straight edge along +X,
     two 3.75 m lanes centred on y = 0 (lane 0 right at y = -1.875, lane 1 left at y = +1.875),
     120 km/h = 33.333 m/s; matches sumo_apf.snapshot.Road(). -->
<edges xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance" xsi:noNamespaceSchemaLocation="http://sumo.dlr.de/xsd/edges_file.xsd">
    <edge id="road" from="start" to="end" priority="1" numLanes="2" speed="33.333" width="3.75" spreadType="center"/>
</edges>
