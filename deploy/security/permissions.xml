<?xml version="1.0" encoding="UTF-8"?>
<!--
  Stork permissions (DDS-Security 1.1, builtin Access-Permissions plugin): one grant per process
  identity, matched on the identity certificate's subject (RFC 2253 order: CN first).
  Template: `deploy/stork security init` fills in @NOT_BEFORE@ / @NOT_AFTER@ and signs it (S/MIME)
  with the permissions CA. Anything not allowed here is denied (<default>DENY</default>).

  Writers (each topic has exactly one publishing identity):
    stork/sensor_data, stork/ground_truth, stork/disturbance_report  stork-sim
    stork/robot_state                                                stork-estimator
    stork/swing_plan                                                 stork-planner
    stork/joint_command, stork/wbc_diagnostics                       stork-wbc
    stork/disturbance                                                stork-disturb
  stork-bag reads every topic and publishes none: replaying a recording into a secured running
  stack would let the bag impersonate the simulator or the WBC (docs/security.md, "stork-bag").
-->
<dds xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance"
     xsi:noNamespaceSchemaLocation="http://www.omg.org/spec/DDS-Security/20170901/omg_shared_ca_permissions.xsd">
  <permissions>
    <grant name="stork-sim">
      <subject_name>CN=stork-sim,O=Stork</subject_name>
      <validity><not_before>@NOT_BEFORE@</not_before><not_after>@NOT_AFTER@</not_after></validity>
      <allow_rule>
        <domains><id_range><min>0</min><max>232</max></id_range></domains>
        <publish><topics>
          <topic>stork/sensor_data</topic>
          <topic>stork/ground_truth</topic>
          <topic>stork/disturbance_report</topic>
        </topics></publish>
        <subscribe><topics>
          <topic>stork/joint_command</topic>
          <topic>stork/disturbance</topic>
        </topics></subscribe>
      </allow_rule>
      <default>DENY</default>
    </grant>

    <grant name="stork-estimator">
      <subject_name>CN=stork-estimator,O=Stork</subject_name>
      <validity><not_before>@NOT_BEFORE@</not_before><not_after>@NOT_AFTER@</not_after></validity>
      <allow_rule>
        <domains><id_range><min>0</min><max>232</max></id_range></domains>
        <publish><topics>
          <topic>stork/robot_state</topic>
        </topics></publish>
        <subscribe><topics>
          <topic>stork/sensor_data</topic>
          <topic>stork/ground_truth</topic>
        </topics></subscribe>
      </allow_rule>
      <default>DENY</default>
    </grant>

    <grant name="stork-planner">
      <subject_name>CN=stork-planner,O=Stork</subject_name>
      <validity><not_before>@NOT_BEFORE@</not_before><not_after>@NOT_AFTER@</not_after></validity>
      <allow_rule>
        <domains><id_range><min>0</min><max>232</max></id_range></domains>
        <publish><topics>
          <topic>stork/swing_plan</topic>
        </topics></publish>
        <subscribe><topics>
          <topic>stork/robot_state</topic>
        </topics></subscribe>
      </allow_rule>
      <default>DENY</default>
    </grant>

    <grant name="stork-wbc">
      <subject_name>CN=stork-wbc,O=Stork</subject_name>
      <validity><not_before>@NOT_BEFORE@</not_before><not_after>@NOT_AFTER@</not_after></validity>
      <allow_rule>
        <domains><id_range><min>0</min><max>232</max></id_range></domains>
        <publish><topics>
          <topic>stork/joint_command</topic>
          <topic>stork/wbc_diagnostics</topic>
        </topics></publish>
        <subscribe><topics>
          <topic>stork/robot_state</topic>
          <topic>stork/swing_plan</topic>
          <topic>stork/sensor_data</topic>
        </topics></subscribe>
      </allow_rule>
      <default>DENY</default>
    </grant>

    <grant name="stork-disturb">
      <subject_name>CN=stork-disturb,O=Stork</subject_name>
      <validity><not_before>@NOT_BEFORE@</not_before><not_after>@NOT_AFTER@</not_after></validity>
      <allow_rule>
        <domains><id_range><min>0</min><max>232</max></id_range></domains>
        <publish><topics>
          <topic>stork/disturbance</topic>
        </topics></publish>
        <subscribe><topics>
          <topic>stork/disturbance_report</topic>
        </topics></subscribe>
      </allow_rule>
      <default>DENY</default>
    </grant>

    <grant name="stork-bag">
      <subject_name>CN=stork-bag,O=Stork</subject_name>
      <validity><not_before>@NOT_BEFORE@</not_before><not_after>@NOT_AFTER@</not_after></validity>
      <allow_rule>
        <domains><id_range><min>0</min><max>232</max></id_range></domains>
        <subscribe><topics>
          <topic>stork/*</topic>
        </topics></subscribe>
      </allow_rule>
      <default>DENY</default>
    </grant>
  </permissions>
</dds>
