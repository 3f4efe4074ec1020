<?xml version="1.0" encoding="UTF-8"?>
<!--
  Fast DDS profiles of the polode_ros nodes (rmw_fastrtps_cpp), set by the nodes at start-up
  unless FASTRTPS_DEFAULT_PROFILES_FILE (or RMW_FASTRTPS_USE_QOS_FROM_XML) is already set.
  Readers allocate each sample's memory as it comes and free it once taken (DYNAMIC): with
  rmw_fastrtps' default (PREALLOCATED_WITH_REALLOC) a reader's buffers grow to the largest
  sample ever received and stay that size, so one 16 MB message from anyone on the topic
  cost a node that memory for good.  Writers keep rmw_fastrtps' defaults (synchronous
  publication since Humble, PREALLOCATED_WITH_REALLOC): with RMW_FASTRTPS_USE_QOS_FROM_XML
  both come from this file, so both are written out.  (Asynchronous publication with a
  keep-last-1 writer loses commands a slow reader had not yet been sent.)
-->
<dds xmlns="http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles">
  <profiles>
    <publisher profile_name="polode default publisher" is_default_profile="true">
      <qos>
        <publishMode>
          <kind>SYNCHRONOUS</kind>
        </publishMode>
      </qos>
      <historyMemoryPolicy>PREALLOCATED_WITH_REALLOC</historyMemoryPolicy>
    </publisher>
    <subscriber profile_name="polode default subscriber" is_default_profile="true">
      <historyMemoryPolicy>DYNAMIC</historyMemoryPolicy>
    </subscriber>
  </profiles>
</dds>
