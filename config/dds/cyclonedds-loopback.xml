<?xml version="1.0" encoding="UTF-8"?>
<!-- Cyclone DDS, loopback only: the `lo` interface, no multicast, unicast discovery of
     participants on 127.0.0.1 (participant indices 0..32, so up to 33 DDS processes on
     this machine). Nothing leaves the machine. attentiond uses it in fake mode unless the
     config names another file (ros2.dds_config); the tests use it too (docs/ros2.md). -->
<CycloneDDS xmlns="https://cdds.io/config">
  <Domain Id="any">
    <General>
      <Interfaces>
        <NetworkInterface name="lo" multicast="false"/>
      </Interfaces>
      <AllowMulticast>false</AllowMulticast>
    </General>
    <Discovery>
      <ParticipantIndex>auto</ParticipantIndex>
      <MaxAutoParticipantIndex>32</MaxAutoParticipantIndex>
      <Peers>
        <Peer address="127.0.0.1"/>
      </Peers>
    </Discovery>
  </Domain>
</CycloneDDS>
