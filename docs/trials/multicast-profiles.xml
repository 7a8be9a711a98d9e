<?xml version="1.0" encoding="UTF-8" ?>
<dds xmlns="http://www.eprosima.com">
  <profiles>
    <data_reader profile_name="/psp/world_state">
      <multicastLocatorList>
        <locator><udpv4><address>239.255.0.77</address><port>17777</port></udpv4></locator>
      </multicastLocatorList>
    </data_reader>
  </profiles>
</dds>
