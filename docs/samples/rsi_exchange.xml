<!-- A KUKA RSI exchange as fswgen import rsi reads it: four 12 ms cycles of a KR500 pressing
     its tool down. <Rob> is what the controller sends every cycle (RIst, RSol, AIPos, ASPos,
     Delay and IPOC are RSI's own elements, as in ROS-Industrial's kuka_rsi_hw_interface
     rsi_state.h); MACur (motor currents, A) and FT (the wrist force sensor, N and N m) are the
     two channels this cell's RSI configuration adds (their names are options of the importer).
     <Sen> is the sensor PC's answer with its tool-position correction RKorr (mm). Values are
     illustrative, not measured. -->
<Rob Type="KUKA">
  <RIst X="1950.0000" Y="0.0000" Z="900.0000" A="180.0000" B="0.0000" C="180.0000"/>
  <RSol X="1950.0000" Y="0.0000" Z="900.0000" A="180.0000" B="0.0000" C="180.0000"/>
  <AIPos A1="0.000000" A2="-60.000000" A3="100.000000" A4="0.000000" A5="50.000000" A6="0.000000"/>
  <ASPos A1="0.000000" A2="-60.000000" A3="100.000000" A4="0.000000" A5="50.000000" A6="0.000000"/>
  <MACur A1="1.2500" A2="12.5000" A3="8.7500" A4="0.5000" A5="1.0000" A6="0.2500"/>
  <FT Fx="12.5" Fy="-3.0" Fz="-50.0" Mx="0.4" My="0.1" Mz="1.2"/>
  <Delay D="0"/>
  <IPOC>3615200</IPOC>
</Rob>
<Sen Type="ImFree">
  <RKorr X="0.0000" Y="0.0000" Z="-0.0000" A="0.0000" B="0.0000" C="0.0000"/>
  <IPOC>3615200</IPOC>
</Sen>
<Rob Type="KUKA">
  <RIst X="1950.0000" Y="0.0000" Z="899.9900" A="180.0000" B="0.0000" C="180.0000"/>
  <RSol X="1950.0000" Y="0.0000" Z="899.9900" A="180.0000" B="0.0000" C="180.0000"/>
  <AIPos A1="0.000000" A2="-59.999000" A3="100.000000" A4="0.000000" A5="49.998000" A6="0.000000"/>
  <ASPos A1="0.000000" A2="-59.999000" A3="100.000000" A4="0.000000" A5="49.998000" A6="0.000000"/>
  <MACur A1="1.2500" A2="12.6000" A3="8.7500" A4="0.5000" A5="1.0000" A6="0.2500"/>
  <FT Fx="12.5" Fy="-3.0" Fz="350.0" Mx="0.4" My="0.1" Mz="1.2"/>
  <Delay D="0"/>
  <IPOC>3615212</IPOC>
</Rob>
<Sen Type="ImFree">
  <RKorr X="0.0000" Y="0.0000" Z="-0.0100" A="0.0000" B="0.0000" C="0.0000"/>
  <IPOC>3615212</IPOC>
</Sen>
<Rob Type="KUKA">
  <RIst X="1950.0000" Y="0.0000" Z="899.9800" A="180.0000" B="0.0000" C="180.0000"/>
  <RSol X="1950.0000" Y="0.0000" Z="899.9800" A="180.0000" B="0.0000" C="180.0000"/>
  <AIPos A1="0.000000" A2="-59.998000" A3="100.000000" A4="0.000000" A5="49.996000" A6="0.000000"/>
  <ASPos A1="0.000000" A2="-59.998000" A3="100.000000" A4="0.000000" A5="49.996000" A6="0.000000"/>
  <MACur A1="1.2500" A2="12.7000" A3="8.7500" A4="0.5000" A5="1.0000" A6="0.2500"/>
  <FT Fx="12.5" Fy="-3.0" Fz="750.0" Mx="0.4" My="0.1" Mz="1.2"/>
  <Delay D="0"/>
  <IPOC>3615224</IPOC>
</Rob>
<Sen Type="ImFree">
  <RKorr X="0.0000" Y="0.0000" Z="-0.0200" A="0.0000" B="0.0000" C="0.0000"/>
  <IPOC>3615224</IPOC>
</Sen>
<Rob Type="KUKA">
  <RIst X="1950.0000" Y="0.0000" Z="899.9700" A="180.0000" B="0.0000" C="180.0000"/>
  <RSol X="1950.0000" Y="0.0000" Z="899.9700" A="180.0000" B="0.0000" C="180.0000"/>
  <AIPos A1="0.000000" A2="-59.997000" A3="100.000000" A4="0.000000" A5="49.994000" A6="0.000000"/>
  <ASPos A1="0.000000" A2="-59.997000" A3="100.000000" A4="0.000000" A5="49.994000" A6="0.000000"/>
  <MACur A1="1.2500" A2="12.8000" A3="8.7500" A4="0.5000" A5="1.0000" A6="0.2500"/>
  <FT Fx="12.5" Fy="-3.0" Fz="1150.0" Mx="0.4" My="0.1" Mz="1.2"/>
  <Delay D="0"/>
  <IPOC>3615236</IPOC>
</Rob>
<Sen Type="ImFree">
  <RKorr X="0.0000" Y="0.0000" Z="-0.0300" A="0.0000" B="0.0000" C="0.0000"/>
  <IPOC>3615236</IPOC>
</Sen>
