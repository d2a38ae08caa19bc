<?xml version="1.0" encoding="UTF-8"?>
<!--
  Stork domain governance (DDS-Security 1.1, builtin Access-Permissions plugin).
  Template: `deploy/stork security init` copies it into the generated directory and signs it
  (S/MIME, openssl smime -sign) with the permissions CA. docs/security.md explains each setting.

  Every Stork domain id (0..232, tests pick their own) follows one rule:
  - only authenticated participants may join, and only with a valid permissions document;
  - the whole RTPS message is encrypted (rtps_protection_kind), and so are discovery (SEDP)
    and the participant's liveliness messages;
  - every topic has read and write access control: an endpoint needs a grant in permissions.xml;
  - endpoint discovery and liveliness of every topic are protected, and submessages (metadata)
    and payloads (data) are encrypted with AES-GCM (defence in depth on top of the RTPS layer).
-->
<dds xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance"
     xsi:noNamespaceSchemaLocation="http://www.omg.org/spec/DDS-SECURITY/20170901/omg_shared_ca_governance.xsd">
  <domain_access_rules>
    <domain_rule>
      <domains>
        <id_range><min>0</min><max>232</max></id_range>
      </domains>
      <allow_unauthenticated_participants>false</allow_unauthenticated_participants>
      <enable_join_access_control>true</enable_join_access_control>
      <discovery_protection_kind>ENCRYPT</discovery_protection_kind>
      <liveliness_protection_kind>ENCRYPT</liveliness_protection_kind>
      <rtps_protection_kind>ENCRYPT</rtps_protection_kind>
      <topic_access_rules>
        <topic_rule>
          <topic_expression>*</topic_expression>
          <enable_discovery_protection>true</enable_discovery_protection>
          <enable_liveliness_protection>true</enable_liveliness_protection>
          <enable_read_access_control>true</enable_read_access_control>
          <enable_write_access_control>true</enable_write_access_control>
          <metadata_protection_kind>ENCRYPT</metadata_protection_kind>
          <data_protection_kind>ENCRYPT</data_protection_kind>
        </topic_rule>
      </topic_access_rules>
    </domain_rule>
  </domain_access_rules>
</dds>
