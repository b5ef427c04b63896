<?xml version="1.0" encoding="UTF-8"?>
<!--
  The QoS of every topic of a Sextant run (docs/runtime.md, "QoS"): one data_writer and one
  data_reader profile per topic, named sextant.<topic>.writer / .reader, plus
  sextant.telemetry.observer for observers that must never slow the world down. The programs
  are built with this file (sextant::dds embeds it) and use it unless the participant profile
  file they are given (profiles/loopback.xml, udp.xml, or a file of one's own) defines profiles
  of these names itself: define all of them there, or none.

  What every profile says, and why:
  - History KEEP_LAST 1: only the newest sample of anything matters (the command reader keeps
    64, since one topic carries the answers of many agents when the topics are shared).
  - sensing and command are BEST_EFFORT (a late sample is worth less than the next one; in
    lockstep the world sends the sensing of silent agents again), bounded, unkeyed and
    preallocated, and go through the SHM transport, never by data sharing (Fast DDS's default
    AUTO would take it for these types): a data-sharing writer wakes each reader by locking a
    mutex in the reader's shared segment that is not robust, so an agent killed while that
    mutex was held (a crash fault, kill -9, a real crash) left the world's reader thread to
    time out on it and abort ('Interprocess mutex timeout when locking', 2 of 100 runs of 64
    agents with crashes), where the SHM transport's ports survive a dead process.
  - formation_spec and agent_status are RELIABLE and TRANSIENT_LOCAL (a restarted agent gets its
    spec again; the world sees agents that became ready before it subscribed), keyed by agent
    (no limit on instances), allocated by size: the generated maximum of their unbounded
    sequences assumes 100 elements.
  - telemetry: a RELIABLE writer, VOLATILE; observers read it BEST_EFFORT.
  - Reliable writers heartbeat every 100 ms (the 3 s default is far too slow for a control loop
    that loses a packet; at 20 ms, 256 idle agents took more than half of a 2-core machine).
  - Liveliness: an agent's status writer MANUAL_BY_TOPIC with a 1 s lease, asserted by the
    agent's main loop every 250 ms (a hung agent is lost as surely as a dead one); the world's
    spec writer AUTOMATIC with a 3 s lease (how an agent knows its world: participants have no
    lease, profiles/loopback.xml).
  - Writes are SYNCHRONOUS (the world completes a round on the thread that receives its last
    command and writes the next round from there).
  The one thing set in code (sextant/dds/qos.cpp): an SHM external locator on every writer,
  which Fast DDS 2.9.1's XML cannot name.
-->
<dds xmlns="http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles">
  <profiles>
    <!-- formation_spec: world -> agents -->
    <data_writer profile_name="sextant.formation_spec.writer">
      <topic>
        <historyQos><kind>KEEP_LAST</kind><depth>1</depth></historyQos>
        <resourceLimitsQos>
          <max_samples>0</max_samples>
          <max_instances>0</max_instances>
          <max_samples_per_instance>1</max_samples_per_instance>
          <allocated_samples>8</allocated_samples>
        </resourceLimitsQos>
      </topic>
      <qos>
        <durability><kind>TRANSIENT_LOCAL</kind></durability>
        <reliability><kind>RELIABLE</kind></reliability>
        <liveliness>
          <kind>AUTOMATIC</kind>
          <lease_duration><sec>3</sec></lease_duration>
          <announcement_period><sec>0</sec><nanosec>500000000</nanosec></announcement_period>
        </liveliness>
        <publishMode><kind>SYNCHRONOUS</kind></publishMode>
      </qos>
      <times><heartbeatPeriod><sec>0</sec><nanosec>100000000</nanosec></heartbeatPeriod></times>
      <historyMemoryPolicy>DYNAMIC_REUSABLE</historyMemoryPolicy>
    </data_writer>
    <data_reader profile_name="sextant.formation_spec.reader">
      <topic>
        <historyQos><kind>KEEP_LAST</kind><depth>1</depth></historyQos>
        <resourceLimitsQos>
          <max_samples>0</max_samples>
          <max_instances>0</max_instances>
          <max_samples_per_instance>1</max_samples_per_instance>
          <allocated_samples>8</allocated_samples>
        </resourceLimitsQos>
      </topic>
      <qos>
        <durability><kind>TRANSIENT_LOCAL</kind></durability>
        <reliability><kind>RELIABLE</kind></reliability>
        <liveliness>
          <kind>AUTOMATIC</kind>
          <lease_duration><sec>3</sec></lease_duration>
        </liveliness>
      </qos>
      <historyMemoryPolicy>DYNAMIC_REUSABLE</historyMemoryPolicy>
    </data_reader>

    <!-- sensing/<i>: world -> agent i -->
    <data_writer profile_name="sextant.sensing.writer">
      <topic>
        <historyQos><kind>KEEP_LAST</kind><depth>1</depth></historyQos>
        <resourceLimitsQos><allocated_samples>2</allocated_samples></resourceLimitsQos>
      </topic>
      <qos>
        <data_sharing><kind>OFF</kind></data_sharing>
        <durability><kind>VOLATILE</kind></durability>
        <reliability><kind>BEST_EFFORT</kind></reliability>
        <publishMode><kind>SYNCHRONOUS</kind></publishMode>
      </qos>
      <times><heartbeatPeriod><sec>0</sec><nanosec>100000000</nanosec></heartbeatPeriod></times>
      <historyMemoryPolicy>PREALLOCATED_WITH_REALLOC</historyMemoryPolicy>
    </data_writer>
    <data_reader profile_name="sextant.sensing.reader">
      <topic>
        <historyQos><kind>KEEP_LAST</kind><depth>1</depth></historyQos>
        <resourceLimitsQos><allocated_samples>2</allocated_samples></resourceLimitsQos>
      </topic>
      <qos>
        <data_sharing><kind>OFF</kind></data_sharing>
        <durability><kind>VOLATILE</kind></durability>
        <reliability><kind>BEST_EFFORT</kind></reliability>
      </qos>
      <historyMemoryPolicy>PREALLOCATED_WITH_REALLOC</historyMemoryPolicy>
    </data_reader>

    <!-- command: agents -> world -->
    <data_writer profile_name="sextant.command.writer">
      <topic>
        <historyQos><kind>KEEP_LAST</kind><depth>1</depth></historyQos>
        <resourceLimitsQos><allocated_samples>2</allocated_samples></resourceLimitsQos>
      </topic>
      <qos>
        <data_sharing><kind>OFF</kind></data_sharing>
        <durability><kind>VOLATILE</kind></durability>
        <reliability><kind>BEST_EFFORT</kind></reliability>
        <publishMode><kind>SYNCHRONOUS</kind></publishMode>
      </qos>
      <times><heartbeatPeriod><sec>0</sec><nanosec>100000000</nanosec></heartbeatPeriod></times>
      <historyMemoryPolicy>PREALLOCATED_WITH_REALLOC</historyMemoryPolicy>
    </data_writer>
    <data_reader profile_name="sextant.command.reader">
      <topic>
        <historyQos><kind>KEEP_LAST</kind><depth>64</depth></historyQos>
        <resourceLimitsQos><allocated_samples>64</allocated_samples></resourceLimitsQos>
      </topic>
      <qos>
        <data_sharing><kind>OFF</kind></data_sharing>
        <durability><kind>VOLATILE</kind></durability>
        <reliability><kind>BEST_EFFORT</kind></reliability>
      </qos>
      <historyMemoryPolicy>PREALLOCATED_WITH_REALLOC</historyMemoryPolicy>
    </data_reader>

    <!-- agent_status: agents -> world, observers -->
    <data_writer profile_name="sextant.agent_status.writer">
      <topic>
        <historyQos><kind>KEEP_LAST</kind><depth>1</depth></historyQos>
        <resourceLimitsQos>
          <max_samples>0</max_samples>
          <max_instances>0</max_instances>
          <max_samples_per_instance>1</max_samples_per_instance>
          <allocated_samples>8</allocated_samples>
        </resourceLimitsQos>
      </topic>
      <qos>
        <durability><kind>TRANSIENT_LOCAL</kind></durability>
        <reliability><kind>RELIABLE</kind></reliability>
        <liveliness>
          <kind>MANUAL_BY_TOPIC</kind>
          <lease_duration><sec>1</sec></lease_duration>
          <announcement_period><sec>0</sec><nanosec>250000000</nanosec></announcement_period>
        </liveliness>
        <publishMode><kind>SYNCHRONOUS</kind></publishMode>
      </qos>
      <times><heartbeatPeriod><sec>0</sec><nanosec>100000000</nanosec></heartbeatPeriod></times>
      <historyMemoryPolicy>DYNAMIC_REUSABLE</historyMemoryPolicy>
    </data_writer>
    <data_reader profile_name="sextant.agent_status.reader">
      <topic>
        <historyQos><kind>KEEP_LAST</kind><depth>1</depth></historyQos>
        <resourceLimitsQos>
          <max_samples>0</max_samples>
          <max_instances>0</max_instances>
          <max_samples_per_instance>1</max_samples_per_instance>
          <allocated_samples>8</allocated_samples>
        </resourceLimitsQos>
      </topic>
      <qos>
        <durability><kind>TRANSIENT_LOCAL</kind></durability>
        <reliability><kind>RELIABLE</kind></reliability>
        <liveliness>
          <kind>MANUAL_BY_TOPIC</kind>
          <lease_duration><sec>1</sec></lease_duration>
        </liveliness>
      </qos>
      <historyMemoryPolicy>DYNAMIC_REUSABLE</historyMemoryPolicy>
    </data_reader>

    <!-- telemetry: world -> observers -->
    <data_writer profile_name="sextant.telemetry.writer">
      <topic>
        <historyQos><kind>KEEP_LAST</kind><depth>1</depth></historyQos>
        <resourceLimitsQos><allocated_samples>2</allocated_samples></resourceLimitsQos>
      </topic>
      <qos>
        <durability><kind>VOLATILE</kind></durability>
        <reliability><kind>RELIABLE</kind></reliability>
        <publishMode><kind>SYNCHRONOUS</kind></publishMode>
      </qos>
      <times><heartbeatPeriod><sec>0</sec><nanosec>100000000</nanosec></heartbeatPeriod></times>
      <historyMemoryPolicy>DYNAMIC_REUSABLE</historyMemoryPolicy>
    </data_writer>
    <data_reader profile_name="sextant.telemetry.reader">
      <topic>
        <historyQos><kind>KEEP_LAST</kind><depth>1</depth></historyQos>
        <resourceLimitsQos><allocated_samples>2</allocated_samples></resourceLimitsQos>
      </topic>
      <qos>
        <durability><kind>VOLATILE</kind></durability>
        <reliability><kind>RELIABLE</kind></reliability>
      </qos>
      <historyMemoryPolicy>DYNAMIC_REUSABLE</historyMemoryPolicy>
    </data_reader>
    <data_reader profile_name="sextant.telemetry.observer">
      <topic>
        <historyQos><kind>KEEP_LAST</kind><depth>1</depth></historyQos>
        <resourceLimitsQos><allocated_samples>2</allocated_samples></resourceLimitsQos>
      </topic>
      <qos>
        <durability><kind>VOLATILE</kind></durability>
        <reliability><kind>BEST_EFFORT</kind></reliability>
      </qos>
      <historyMemoryPolicy>DYNAMIC_REUSABLE</historyMemoryPolicy>
    </data_reader>
  </profiles>
</dds>
