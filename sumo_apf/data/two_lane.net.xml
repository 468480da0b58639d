<?xml version="1.0" encoding="UTF-8"?>

<!-- generated on 2026-12-15T14:15:06.505878+00:00 by Eclipse SUMO netconvert 1.28.0
<netconvertConfiguration xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance" xsi:noNamespaceSchemaLocation="http://sumo.dlr.de/xsd/netconvertConfiguration.xsd">

    <input>
        <node-files value="two_lane.nod.xml"/>
        <edge-files value="two_lane.edg.xml"/>
    </input>

    <output>
        <precision value="3"/>
        <output-file value="two_lane.net.xml"/>
    </output>

    <processing>
        <offset.disable-normalization value="true"/>
    </processing>

    <junctions>
        <no-internal-links value="true"/>
        <no-turnarounds value="true"/>
    </junctions>

</netconvertConfiguration>
-->

<net version="1.20" junctionCornerDetail="5" limitTurnSpeed="5.500" xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance" xsi:noNamespaceSchemaLocation="http://sumo.dlr.de/xsd/net_file.xsd">

    <location netOffset="0.000,0.000" convBoundary="0.000,0.000,3000.000,0.000" origBoundary="0.000,0.000,3000.000,0.000" projParameter="!"/>

    <edge id="road" from="start" to="end" priority="1" spreadType="center">
        <lane id="road_0" index="0" speed="33.333" length="3000.000" width="3.750" shape="0.000,-1.875 3000.000,-1.875"/>
        <lane id="road_1" index="1" speed="33.333" length="3000.000" width="3.750" shape="0.000,1.875 3000.000,1.875"/>
    </edge>

    <junction id="end" type="dead_end" x="3000.000" y="0.000" incLanes="road_0 road_1" intLanes="" shape="3000.000,-3.750 3000.000,3.750"/>
    <junction id="start" type="dead_end" x="0.000" y="0.000" incLanes="" intLanes="" shape="0.000,3.750 0.000,-3.750"/>

</net>
