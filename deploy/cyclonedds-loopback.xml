<?xml version="1.0" encoding="UTF-8"?>
<!-- The project's default Cyclone DDS config: loopback only, no multicast, unicast discovery on
     127.0.0.1. Every program uses it unless CYCLONEDDS_URI or --dds-config says otherwise.
     Large samples (camera frames) want big UDP messages and a socket buffer of at most 4 MiB
     (net.core.rmem_max here; asking for more makes participant creation fail). -->
<CycloneDDS xmlns="https://cdds.io/config">
  <Domain Id="any">
    <General>
      <Interfaces><NetworkInterface name="lo"/></Interfaces>
      <AllowMulticast>false</AllowMulticast>
      <MaxMessageSize>65500B</MaxMessageSize>
    </General>
    <Internal>
      <SocketReceiveBufferSize min="default" max="4MiB"/>
    </Internal>
    <Discovery>
      <ParticipantIndex>auto</ParticipantIndex>
      <MaxAutoParticipantIndex>100</MaxAutoParticipantIndex>
      <Peers><Peer address="127.0.0.1"/></Peers>
    </Discovery>
  </Domain>
</CycloneDDS>
