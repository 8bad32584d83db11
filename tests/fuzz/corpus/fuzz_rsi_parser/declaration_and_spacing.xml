<?xml version="1.0"?>
<Rob  TYPE = 'KUKA' >
  <IPOC> 99 </IPOC>
  <ESPos E1="1e3" E2="+2.5" E3="-0" E4="inf" E5="nan" E6=" 7 "/>
</Rob>
