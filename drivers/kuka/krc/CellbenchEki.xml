<!-- EthernetKRL channel of the cellbench motion server (KUKA.EthernetKRL 2.x / 3.x).
     Copy to C:\KRC\ROBOTER\Config\User\Common\EthernetKRL\CellbenchEki.xml (see INSTALL.md).
     The robot is the TCP server on INTERNAL/PORT; the cellbench PC connects as the client.
     Record layout: docs/kuka.md. Checked against the driver by tests/drivers/kuka/krc_files_test. -->
<ETHERNETKRL>
  <CONFIGURATION>
    <EXTERNAL>
      <TYPE>Client</TYPE>                      <!-- the external system (PC) is the client -->
    </EXTERNAL>
    <INTERNAL>
      <ENVIRONMENT>Program</ENVIRONMENT>       <!-- channel lives with the robot program -->
      <BUFFERING Mode="FIFO" Limit="64"/>      <!-- up to 64 queued CbMove records -->
      <BUFFSIZE Limit="16384"/>
      <TIMEOUT Connect="60000"/>
      <ALIVE Set_Flag="70"/>                   <!-- $FLAG[70] TRUE while the PC is connected -->
      <IP>172.31.1.147</IP>                    <!-- robot-side address of the KLI: adapt -->
      <PORT>54600</PORT>
      <PROTOCOL>TCP</PROTOCOL>
      <Messages Display="disabled" Logging="error"/>
    </INTERNAL>
  </CONFIGURATION>
  <RECEIVE>
    <XML>
      <ELEMENT Tag="CbMove/@Id" Type="INT"/>
      <ELEMENT Tag="CbMove/@Type" Type="INT"/>
      <ELEMENT Tag="CbMove/@X" Type="REAL"/>
      <ELEMENT Tag="CbMove/@Y" Type="REAL"/>
      <ELEMENT Tag="CbMove/@Z" Type="REAL"/>
      <ELEMENT Tag="CbMove/@A" Type="REAL"/>
      <ELEMENT Tag="CbMove/@B" Type="REAL"/>
      <ELEMENT Tag="CbMove/@C" Type="REAL"/>
      <ELEMENT Tag="CbMove/@Vel" Type="REAL"/>
      <ELEMENT Tag="CbMove/@Acc" Type="REAL"/>
      <ELEMENT Tag="CbMove/@Blend" Type="REAL"/>
      <ELEMENT Tag="CbMove/@Tool" Type="INT"/>
      <ELEMENT Tag="CbMove/@Base" Type="INT"/>
      <ELEMENT Tag="CbMove" Set_Flag="71"/>    <!-- a complete CbMove arrived -->
      <ELEMENT Tag="CbStop/@Id" Type="INT"/>
      <ELEMENT Tag="CbStop" Set_Flag="72"/>    <!-- stop request: interrupt 20 in cellbench.src -->
    </XML>
  </RECEIVE>
  <SEND>
    <XML>
      <ELEMENT Tag="CbState/@Id"/>
      <ELEMENT Tag="CbState/@Event"/>
      <ELEMENT Tag="CbState/@Text"/>
      <ELEMENT Tag="CbState/@X"/>
      <ELEMENT Tag="CbState/@Y"/>
      <ELEMENT Tag="CbState/@Z"/>
      <ELEMENT Tag="CbState/@A"/>
      <ELEMENT Tag="CbState/@B"/>
      <ELEMENT Tag="CbState/@C"/>
      <ELEMENT Tag="CbState/@A1"/>
      <ELEMENT Tag="CbState/@A2"/>
      <ELEMENT Tag="CbState/@A3"/>
      <ELEMENT Tag="CbState/@A4"/>
      <ELEMENT Tag="CbState/@A5"/>
      <ELEMENT Tag="CbState/@A6"/>
    </XML>
  </SEND>
</ETHERNETKRL>
