<?xml version="1.0" encoding="UTF-8" ?>
<!--
  Stork's QoS: the ONE place where DDS quality of service is set (docs/dds.md explains each choice).
  Code selects profiles by name (common/dds/qos.h) and never changes QoS after loading them.

  Profiles
    stork_participant_lockstep / _realtime   participants (short lease: a killed peer unmatches in ~2 s)
    stork_lockstep_stream_writer / _reader   per-tick streams in lockstep (control and monitor):
                                             every sample delivered
    stork_realtime_stream_writer / _reader   per-tick control streams in realtime: newest sample only
    stork_realtime_monitor_writer / _reader  per-tick evaluation streams in realtime (+ 5 ms deadline)
    stork_event_writer / _reader             disturbance requests (both modes, transient-local)
    stork_report_writer / _reader            disturbance reports (both modes, transient-local)
    ..._udp                                  each of the above for an isolated process (stork-sim):
                                             UDPv4 only, data-sharing OFF (a killed peer cannot
                                             leave a lock in its shared memory)

  Latency levers (measured in docs/dds.md): data-sharing delivery (bounded types only: SensorData
  and JointCommand; fastddsgen 2.3.0 reports the types with an enum unbounded, docs/dds.md),
  synchronous publication (no publisher thread hop), WaitSets in the reading thread (set in code,
  which is not QoS), BEST_EFFORT + KEEP_LAST 1 for realtime streams.
-->
<dds xmlns="http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles">
  <profiles>
    <!-- The one transport of the `_udp` participants (at the end of this file). The shared ones
         have Fast DDS's builtin pair (SHM + UDPv4) with its defaults. A longer SHM port health
         check than the default 1 s was tried against a hang of 2.9.1's port watchdog (docs/dds.md
         "Transports") and is no fix: a participant checks every port it opens, and a port that a
         killed process listened on then holds up its restart for the whole timeout (at 10 s the
         planner restarted in test_faults did not come back within the run; at 1 s it does). -->
    <transport_descriptors>
      <transport_descriptor>
        <transport_id>stork_udp</transport_id>
        <type>UDPv4</type>
      </transport_descriptor>
    </transport_descriptors>

    <participant profile_name="stork_participant_lockstep">
      <rtps>
        <builtin>
          <discovery_config>
            <leaseDuration><sec>2</sec></leaseDuration>
            <leaseAnnouncement><sec>0</sec><nanosec>500000000</nanosec></leaseAnnouncement>
          </discovery_config>
        </builtin>
      </rtps>
    </participant>

    <participant profile_name="stork_participant_realtime">
      <rtps>
        <builtin>
          <discovery_config>
            <leaseDuration><sec>2</sec></leaseDuration>
            <leaseAnnouncement><sec>0</sec><nanosec>500000000</nanosec></leaseAnnouncement>
          </discovery_config>
        </builtin>
      </rtps>
    </participant>

    <!-- Lockstep: reliable and keep-all, so every tick reaches every reader (determinism, logging).
         A stuck reader blocks write() for at most max_blocking_time; the writer reports it. No DDS
         deadline and no finite liveliness lease (as on the realtime control path): each re-arms a
         timer of Fast DDS's event thread on every sample, a thread wake-up per message. The 200 ms
         ones they had were only a coarse "stream stalled" alarm; in lockstep the simulator's per-tick
         command timeout and the services' input watchdogs see a stalled stream. They
         went in session 9, once the two start-up races a faster lockstep exposed were fixed
         (docs/dds.md "Lockstep cost"). VOLATILE: a recorder's reader that matches late misses the
         first samples, so a recording `deploy/stork up` starts the simulator only once the
         recorder has a reader for every per-tick topic; TRANSIENT_LOCAL writers would hand it their history
         but made a lockstep tick ~12 % slower (docs/dds.md "Late recorders"). -->
    <data_writer profile_name="stork_lockstep_stream_writer">
      <topic>
        <historyQos><kind>KEEP_ALL</kind></historyQos>
        <resourceLimitsQos>
          <max_samples>1024</max_samples>
          <allocated_samples>64</allocated_samples>
        </resourceLimitsQos>
      </topic>
      <qos>
        <reliability>
          <kind>RELIABLE</kind>
          <max_blocking_time><sec>1</sec></max_blocking_time>
        </reliability>
        <durability><kind>VOLATILE</kind></durability>
        <publishMode><kind>SYNCHRONOUS</kind></publishMode>
        <data_sharing><kind>AUTOMATIC</kind></data_sharing>
      </qos>
      <!-- Reliable over UDP: readers acknowledge on a writer's heartbeat. Fast DDS's default
           period (3 s) would let 1 kHz samples pile up unacknowledged (and a process exit lose
           the unrepaired last ones); 20 ms keeps the history short. -->
      <times><heartbeatPeriod><sec>0</sec><nanosec>20000000</nanosec></heartbeatPeriod></times>
    </data_writer>

    <data_reader profile_name="stork_lockstep_stream_reader">
      <topic>
        <historyQos><kind>KEEP_ALL</kind></historyQos>
        <resourceLimitsQos>
          <max_samples>1024</max_samples>
          <allocated_samples>64</allocated_samples>
        </resourceLimitsQos>
      </topic>
      <qos>
        <reliability><kind>RELIABLE</kind></reliability>
        <durability><kind>VOLATILE</kind></durability>
        <data_sharing><kind>AUTOMATIC</kind></data_sharing>
      </qos>
    </data_reader>

    <!-- Realtime: every process works on the newest sample; an old one is worth nothing, so the
         readers take no retransmission (BEST_EFFORT) and keep a one-deep history. The writers
         offer RELIABLE with a 64-deep history (64 ms at 1 kHz) for one reader only: the recorder
         (stork-bag matches the writer's reliability), which repairs what a stall of its CPU or of
         a bursting publisher made it miss; a best-effort reader of a reliable writer is sent
         each sample once and never waits for a repair or blocks the writer (KEEP_LAST). With the
         BEST_EFFORT writers of session 5, `deploy/stork bagload 0.5` under a 15 ms stall every
         0.7 s lost 59-153 samples per per-tick topic; with these, none (docs/bag.md). No DDS deadline on these control-path
         streams and no finite liveliness lease either: Fast DDS re-arms the deadline timer and
         asserts reader-side liveliness (a timer restart) on every sample, each a wake-up of its
         event thread per message (measured in docs/dds.md). Per-tick staleness and silent peers are
         detected by the application watchdog (common/dds/watchdog.h) instead, within 5 ms. -->
    <data_writer profile_name="stork_realtime_stream_writer">
      <topic>
        <historyQos><kind>KEEP_LAST</kind><depth>64</depth></historyQos>
      </topic>
      <qos>
        <reliability><kind>RELIABLE</kind></reliability>
        <durability><kind>VOLATILE</kind></durability>
        <publishMode><kind>SYNCHRONOUS</kind></publishMode>
        <data_sharing><kind>AUTOMATIC</kind></data_sharing>
      </qos>
    </data_writer>

    <data_reader profile_name="stork_realtime_stream_reader">
      <topic>
        <historyQos><kind>KEEP_LAST</kind><depth>1</depth></historyQos>
      </topic>
      <qos>
        <reliability><kind>BEST_EFFORT</kind></reliability>
        <durability><kind>VOLATILE</kind></durability>
        <data_sharing><kind>AUTOMATIC</kind></data_sharing>
      </qos>
    </data_reader>

    <!-- Realtime monitor streams (GroundTruth, WbcDiagnostics): off the control path, so they carry
         the DDS alarms: liveliness (a dead simulator/controller is reported after ~100 ms) and the
         coarse deadline, 5 ms = five missed ticks (1 ms deadlines misfire in Fast DDS 2.9.1:
         whole-millisecond granularity, fired early). -->
    <data_writer profile_name="stork_realtime_monitor_writer">
      <topic>
        <historyQos><kind>KEEP_LAST</kind><depth>64</depth></historyQos>
      </topic>
      <qos>
        <reliability><kind>RELIABLE</kind></reliability>
        <durability><kind>VOLATILE</kind></durability>
        <publishMode><kind>SYNCHRONOUS</kind></publishMode>
        <data_sharing><kind>AUTOMATIC</kind></data_sharing>
        <liveliness>
          <kind>AUTOMATIC</kind>
          <lease_duration><sec>0</sec><nanosec>100000000</nanosec></lease_duration>
          <announcement_period><sec>0</sec><nanosec>25000000</nanosec></announcement_period>
        </liveliness>
        <deadline><period><sec>0</sec><nanosec>5000000</nanosec></period></deadline>
      </qos>
    </data_writer>

    <data_reader profile_name="stork_realtime_monitor_reader">
      <topic>
        <historyQos><kind>KEEP_LAST</kind><depth>1</depth></historyQos>
      </topic>
      <qos>
        <reliability><kind>BEST_EFFORT</kind></reliability>
        <durability><kind>VOLATILE</kind></durability>
        <data_sharing><kind>AUTOMATIC</kind></data_sharing>
        <liveliness>
          <kind>AUTOMATIC</kind>
          <lease_duration><sec>0</sec><nanosec>100000000</nanosec></lease_duration>
        </liveliness>
        <deadline><period><sec>0</sec><nanosec>5000000</nanosec></period></deadline>
      </qos>
    </data_reader>

    <!-- Events (Disturbance): rare, must not be lost, keep a short history. TRANSIENT_LOCAL for
         the reason the reports below are: discovery is asymmetric, and a request written once
         stork-disturb's writer matched the simulator's reader, but before that reader matched the
         writer, never reached a VOLATILE reader (the simulator ran a whole demo run without its
         ball). A writer lives as long as its one request (stork-disturb exits after the answer);
         the simulator takes each request id once, so a re-sent history is not applied twice. -->
    <data_writer profile_name="stork_event_writer">
      <topic>
        <historyQos><kind>KEEP_LAST</kind><depth>16</depth></historyQos>
      </topic>
      <qos>
        <reliability>
          <kind>RELIABLE</kind>
          <max_blocking_time><sec>0</sec><nanosec>100000000</nanosec></max_blocking_time>
        </reliability>
        <durability><kind>TRANSIENT_LOCAL</kind></durability>
        <publishMode><kind>SYNCHRONOUS</kind></publishMode>
        <data_sharing><kind>AUTOMATIC</kind></data_sharing>
      </qos>
      <!-- Reliable over UDP: readers acknowledge on a writer's heartbeat. Fast DDS's default
           period (3 s) would let 1 kHz samples pile up unacknowledged (and a process exit lose
           the unrepaired last ones); 20 ms keeps the history short. -->
      <times><heartbeatPeriod><sec>0</sec><nanosec>20000000</nanosec></heartbeatPeriod></times>
    </data_writer>

    <data_reader profile_name="stork_event_reader">
      <topic>
        <historyQos><kind>KEEP_LAST</kind><depth>16</depth></historyQos>
      </topic>
      <qos>
        <reliability><kind>RELIABLE</kind></reliability>
        <durability><kind>TRANSIENT_LOCAL</kind></durability>
        <data_sharing><kind>AUTOMATIC</kind></data_sharing>
      </qos>
    </data_reader>

    <!-- Reports (DisturbanceReport): as events, but TRANSIENT_LOCAL. Discovery is asymmetric: a
         stork-disturb reader can match the simulator's report writer before that writer has
         matched the reader; a volatile writer then drops the immediate ACCEPTED report (seen in
         CI). With transient-local the writer sends its last 16 reports on matching; readers keep
         only the report whose id they asked for. -->
    <data_writer profile_name="stork_report_writer">
      <topic>
        <historyQos><kind>KEEP_LAST</kind><depth>16</depth></historyQos>
      </topic>
      <qos>
        <reliability>
          <kind>RELIABLE</kind>
          <max_blocking_time><sec>0</sec><nanosec>100000000</nanosec></max_blocking_time>
        </reliability>
        <durability><kind>TRANSIENT_LOCAL</kind></durability>
        <publishMode><kind>SYNCHRONOUS</kind></publishMode>
        <data_sharing><kind>AUTOMATIC</kind></data_sharing>
      </qos>
      <!-- Reliable over UDP: readers acknowledge on a writer's heartbeat. Fast DDS's default
           period (3 s) would let 1 kHz samples pile up unacknowledged (and a process exit lose
           the unrepaired last ones); 20 ms keeps the history short. -->
      <times><heartbeatPeriod><sec>0</sec><nanosec>20000000</nanosec></heartbeatPeriod></times>
    </data_writer>

    <data_reader profile_name="stork_report_reader">
      <topic>
        <historyQos><kind>KEEP_LAST</kind><depth>16</depth></historyQos>
      </topic>
      <qos>
        <reliability><kind>RELIABLE</kind></reliability>
        <durability><kind>TRANSIENT_LOCAL</kind></durability>
        <data_sharing><kind>AUTOMATIC</kind></data_sharing>
      </qos>
    </data_reader>

    <!-- Isolated (`_udp`, common/dds/qos.h Memory::kIsolated; stork-sim): each profile above again
         with UDPv4 as the only transport and data-sharing OFF, so the process shares no memory
         with a peer. Fast DDS 2.9.1's data-sharing reader thread (DataSharingListener::run) locks
         an interprocess mutex in its notification segment that every matched writer process
         locks too; a writer SIGKILLed while holding it (or the list mutex of the segment's
         RobustInterprocessCondition) leaves it locked, the lock times out after 1 s and the
         exception ends the reader process (std::terminate; docs/realtime.md). The SHM transport's
         ports are locked the same way. Over UDP the kernel owns everything shared. -->
    <participant profile_name="stork_participant_lockstep_udp">
      <rtps>
        <userTransports><transport_id>stork_udp</transport_id></userTransports>
        <useBuiltinTransports>false</useBuiltinTransports>
        <builtin>
          <discovery_config>
            <leaseDuration><sec>2</sec></leaseDuration>
            <leaseAnnouncement><sec>0</sec><nanosec>500000000</nanosec></leaseAnnouncement>
          </discovery_config>
        </builtin>
      </rtps>
    </participant>

    <participant profile_name="stork_participant_realtime_udp">
      <rtps>
        <userTransports><transport_id>stork_udp</transport_id></userTransports>
        <useBuiltinTransports>false</useBuiltinTransports>
        <builtin>
          <discovery_config>
            <leaseDuration><sec>2</sec></leaseDuration>
            <leaseAnnouncement><sec>0</sec><nanosec>500000000</nanosec></leaseAnnouncement>
          </discovery_config>
        </builtin>
      </rtps>
    </participant>
    <data_writer profile_name="stork_lockstep_stream_writer_udp">
      <topic>
        <historyQos><kind>KEEP_ALL</kind></historyQos>
        <resourceLimitsQos>
          <max_samples>1024</max_samples>
          <allocated_samples>64</allocated_samples>
        </resourceLimitsQos>
      </topic>
      <qos>
        <reliability>
          <kind>RELIABLE</kind>
          <max_blocking_time><sec>1</sec></max_blocking_time>
        </reliability>
        <durability><kind>VOLATILE</kind></durability>
        <publishMode><kind>SYNCHRONOUS</kind></publishMode>
        <data_sharing><kind>OFF</kind></data_sharing>
      </qos>
      <!-- Reliable over UDP: readers acknowledge on a writer's heartbeat. Fast DDS's default
           period (3 s) would let 1 kHz samples pile up unacknowledged (and a process exit lose
           the unrepaired last ones); 20 ms keeps the history short. -->
      <times><heartbeatPeriod><sec>0</sec><nanosec>20000000</nanosec></heartbeatPeriod></times>
    </data_writer>
    <data_reader profile_name="stork_lockstep_stream_reader_udp">
      <topic>
        <historyQos><kind>KEEP_ALL</kind></historyQos>
        <resourceLimitsQos>
          <max_samples>1024</max_samples>
          <allocated_samples>64</allocated_samples>
        </resourceLimitsQos>
      </topic>
      <qos>
        <reliability><kind>RELIABLE</kind></reliability>
        <durability><kind>VOLATILE</kind></durability>
        <data_sharing><kind>OFF</kind></data_sharing>
      </qos>
    </data_reader>
    <data_writer profile_name="stork_realtime_stream_writer_udp">
      <topic>
        <historyQos><kind>KEEP_LAST</kind><depth>64</depth></historyQos>
      </topic>
      <qos>
        <reliability><kind>RELIABLE</kind></reliability>
        <durability><kind>VOLATILE</kind></durability>
        <publishMode><kind>SYNCHRONOUS</kind></publishMode>
        <data_sharing><kind>OFF</kind></data_sharing>
      </qos>
    </data_writer>
    <data_reader profile_name="stork_realtime_stream_reader_udp">
      <topic>
        <historyQos><kind>KEEP_LAST</kind><depth>1</depth></historyQos>
      </topic>
      <qos>
        <reliability><kind>BEST_EFFORT</kind></reliability>
        <durability><kind>VOLATILE</kind></durability>
        <data_sharing><kind>OFF</kind></data_sharing>
      </qos>
    </data_reader>
    <data_writer profile_name="stork_realtime_monitor_writer_udp">
      <topic>
        <historyQos><kind>KEEP_LAST</kind><depth>64</depth></historyQos>
      </topic>
      <qos>
        <reliability><kind>RELIABLE</kind></reliability>
        <durability><kind>VOLATILE</kind></durability>
        <publishMode><kind>SYNCHRONOUS</kind></publishMode>
        <data_sharing><kind>OFF</kind></data_sharing>
        <liveliness>
          <kind>AUTOMATIC</kind>
          <lease_duration><sec>0</sec><nanosec>100000000</nanosec></lease_duration>
          <announcement_period><sec>0</sec><nanosec>25000000</nanosec></announcement_period>
        </liveliness>
        <deadline><period><sec>0</sec><nanosec>5000000</nanosec></period></deadline>
      </qos>
    </data_writer>
    <data_reader profile_name="stork_realtime_monitor_reader_udp">
      <topic>
        <historyQos><kind>KEEP_LAST</kind><depth>1</depth></historyQos>
      </topic>
      <qos>
        <reliability><kind>BEST_EFFORT</kind></reliability>
        <durability><kind>VOLATILE</kind></durability>
        <data_sharing><kind>OFF</kind></data_sharing>
        <liveliness>
          <kind>AUTOMATIC</kind>
          <lease_duration><sec>0</sec><nanosec>100000000</nanosec></lease_duration>
        </liveliness>
        <deadline><period><sec>0</sec><nanosec>5000000</nanosec></period></deadline>
      </qos>
    </data_reader>
    <data_writer profile_name="stork_event_writer_udp">
      <topic>
        <historyQos><kind>KEEP_LAST</kind><depth>16</depth></historyQos>
      </topic>
      <qos>
        <reliability>
          <kind>RELIABLE</kind>
          <max_blocking_time><sec>0</sec><nanosec>100000000</nanosec></max_blocking_time>
        </reliability>
        <durability><kind>TRANSIENT_LOCAL</kind></durability>
        <publishMode><kind>SYNCHRONOUS</kind></publishMode>
        <data_sharing><kind>OFF</kind></data_sharing>
      </qos>
      <!-- Reliable over UDP: readers acknowledge on a writer's heartbeat. Fast DDS's default
           period (3 s) would let 1 kHz samples pile up unacknowledged (and a process exit lose
           the unrepaired last ones); 20 ms keeps the history short. -->
      <times><heartbeatPeriod><sec>0</sec><nanosec>20000000</nanosec></heartbeatPeriod></times>
    </data_writer>
    <data_reader profile_name="stork_event_reader_udp">
      <topic>
        <historyQos><kind>KEEP_LAST</kind><depth>16</depth></historyQos>
      </topic>
      <qos>
        <reliability><kind>RELIABLE</kind></reliability>
        <durability><kind>TRANSIENT_LOCAL</kind></durability>
        <data_sharing><kind>OFF</kind></data_sharing>
      </qos>
    </data_reader>
    <data_writer profile_name="stork_report_writer_udp">
      <topic>
        <historyQos><kind>KEEP_LAST</kind><depth>16</depth></historyQos>
      </topic>
      <qos>
        <reliability>
          <kind>RELIABLE</kind>
          <max_blocking_time><sec>0</sec><nanosec>100000000</nanosec></max_blocking_time>
        </reliability>
        <durability><kind>TRANSIENT_LOCAL</kind></durability>
        <publishMode><kind>SYNCHRONOUS</kind></publishMode>
        <data_sharing><kind>OFF</kind></data_sharing>
      </qos>
      <!-- Reliable over UDP: readers acknowledge on a writer's heartbeat. Fast DDS's default
           period (3 s) would let 1 kHz samples pile up unacknowledged (and a process exit lose
           the unrepaired last ones); 20 ms keeps the history short. -->
      <times><heartbeatPeriod><sec>0</sec><nanosec>20000000</nanosec></heartbeatPeriod></times>
    </data_writer>
    <data_reader profile_name="stork_report_reader_udp">
      <topic>
        <historyQos><kind>KEEP_LAST</kind><depth>16</depth></historyQos>
      </topic>
      <qos>
        <reliability><kind>RELIABLE</kind></reliability>
        <durability><kind>TRANSIENT_LOCAL</kind></durability>
        <data_sharing><kind>OFF</kind></data_sharing>
      </qos>
    </data_reader>
  </profiles>
</dds>
