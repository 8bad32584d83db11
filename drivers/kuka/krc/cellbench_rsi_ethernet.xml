<!-- RSI Ethernet object configuration for cellbench (RSI 3.x / 4.x on KRC4).
     Copy to C:\KRC\ROBOTER\Config\User\Common\SensorInterface\cellbench_rsi_ethernet.xml and
     reference it as ConfigFile of the ETHERNET object in the cellbench_rsi context (INSTALL.md).
     IP_NUMBER/PORT: the cellbench PC (cellbench rsi listen --bind HOST:PORT).
     Checked against the driver defaults by tests/drivers/kuka/krc_files_test. -->
<ROOT>
  <CONFIG>
    <IP_NUMBER>172.31.1.100</IP_NUMBER>   <!-- the cellbench PC on the RSI network: adapt -->
    <PORT>49152</PORT>
    <SENTYPE>ImFree</SENTYPE>             <!-- must equal <Sen Type=""> (RsiWriterConfig) -->
    <ONLYSEND>FALSE</ONLYSEND>
  </CONFIG>
  <SEND>
    <ELEMENTS>
      <ELEMENT TAG="DEF_RIst" TYPE="DOUBLE" INDX="INTERNAL" />
      <ELEMENT TAG="DEF_RSol" TYPE="DOUBLE" INDX="INTERNAL" />
      <ELEMENT TAG="DEF_AIPos" TYPE="DOUBLE" INDX="INTERNAL" />
      <ELEMENT TAG="DEF_ASPos" TYPE="DOUBLE" INDX="INTERNAL" />
      <ELEMENT TAG="DEF_Delay" TYPE="LONG" INDX="INTERNAL" />
    </ELEMENTS>
  </SEND>
  <RECEIVE>
    <ELEMENTS>
      <!-- Cartesian corrections, wired to POSCORR CorrX..CorrC; zero unless cellbench corrects.
           HOLDON="1": a late reply repeats the last value instead of jumping back to zero. -->
      <ELEMENT TAG="RKorr.X" TYPE="DOUBLE" INDX="1" HOLDON="1" />
      <ELEMENT TAG="RKorr.Y" TYPE="DOUBLE" INDX="2" HOLDON="1" />
      <ELEMENT TAG="RKorr.Z" TYPE="DOUBLE" INDX="3" HOLDON="1" />
      <ELEMENT TAG="RKorr.A" TYPE="DOUBLE" INDX="4" HOLDON="1" />
      <ELEMENT TAG="RKorr.B" TYPE="DOUBLE" INDX="5" HOLDON="1" />
      <ELEMENT TAG="RKorr.C" TYPE="DOUBLE" INDX="6" HOLDON="1" />
    </ELEMENTS>
  </RECEIVE>
</ROOT>
