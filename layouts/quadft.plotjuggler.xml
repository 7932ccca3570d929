<?xml version='1.0' encoding='UTF-8'?>
<root>
 <tabbed_widget name="Main Window" parent="main_window">
  <Tab tab_name="velocity" containers="1">
   <Container>
    <DockSplitter orientation="-" sizes="0.333333;0.333333;0.333333" count="3">
     <DockArea name="vx [m/s] world">
      <plot mode="TimeSeries" style="Lines" flip_x="false" flip_y="false">
       <range left="0" right="10" bottom="-1" top="1"/>
       <limitY/>
       <curve name="/quad/ground_truth/velocity/vector/x" color="#1f77b4"/>
       <curve name="/quad/control/velocity_reference/vector/x" color="#d62728"/>
      </plot>
     </DockArea>
     <DockArea name="vy [m/s] world">
      <plot mode="TimeSeries" style="Lines" flip_x="false" flip_y="false">
       <range left="0" right="10" bottom="-1" top="1"/>
       <limitY/>
       <curve name="/quad/ground_truth/velocity/vector/y" color="#1f77b4"/>
       <curve name="/quad/control/velocity_reference/vector/y" color="#d62728"/>
      </plot>
     </DockArea>
     <DockArea name="vz [m/s] world">
      <plot mode="TimeSeries" style="Lines" flip_x="false" flip_y="false">
       <range left="0" right="10" bottom="-1" top="1"/>
       <limitY/>
       <curve name="/quad/ground_truth/velocity/vector/z" color="#1f77b4"/>
       <curve name="/quad/control/velocity_reference/vector/z" color="#d62728"/>
      </plot>
     </DockArea>
    </DockSplitter>
   </Container>
  </Tab>
  <Tab tab_name="attitude" containers="1">
   <Container>
    <DockSplitter orientation="-" sizes="0.333333;0.333333;0.333333" count="3">
     <DockArea name="roll [rad]">
      <plot mode="TimeSeries" style="Lines" flip_x="false" flip_y="false">
       <range left="0" right="10" bottom="-1" top="1"/>
       <limitY/>
       <curve name="/quad/ground_truth/euler/vector/x" color="#1f77b4"/>
       <curve name="/quad/control/attitude_reference/vector/x" color="#d62728"/>
      </plot>
     </DockArea>
     <DockArea name="pitch [rad]">
      <plot mode="TimeSeries" style="Lines" flip_x="false" flip_y="false">
       <range left="0" right="10" bottom="-1" top="1"/>
       <limitY/>
       <curve name="/quad/ground_truth/euler/vector/y" color="#1f77b4"/>
       <curve name="/quad/control/attitude_reference/vector/y" color="#d62728"/>
      </plot>
     </DockArea>
     <DockArea name="yaw (reference: yaw rate under ILOM) [rad]">
      <plot mode="TimeSeries" style="Lines" flip_x="false" flip_y="false">
       <range left="0" right="10" bottom="-1" top="1"/>
       <limitY/>
       <curve name="/quad/ground_truth/euler/vector/z" color="#1f77b4"/>
       <curve name="/quad/control/attitude_reference/vector/z" color="#d62728"/>
      </plot>
     </DockArea>
    </DockSplitter>
   </Container>
  </Tab>
  <Tab tab_name="rotors" containers="1">
   <Container>
    <DockSplitter orientation="-" sizes="0.333333;0.333333;0.333333" count="3">
     <DockArea name="delivered rotor forces [N]">
      <plot mode="TimeSeries" style="Lines" flip_x="false" flip_y="false">
       <range left="0" right="10" bottom="-1" top="1"/>
       <limitY/>
       <curve name="/quad/ground_truth/rotor_forces/rotor1/effort" color="#1f77b4"/>
       <curve name="/quad/ground_truth/rotor_forces/rotor2/effort" color="#d62728"/>
       <curve name="/quad/ground_truth/rotor_forces/rotor3/effort" color="#2ca02c"/>
       <curve name="/quad/ground_truth/rotor_forces/rotor4/effort" color="#ff7f0e"/>
      </plot>
     </DockArea>
     <DockArea name="commanded rotor forces [N]">
      <plot mode="TimeSeries" style="Lines" flip_x="false" flip_y="false">
       <range left="0" right="10" bottom="-1" top="1"/>
       <limitY/>
       <curve name="/quad/rotor_commands/rotor1/effort" color="#1f77b4"/>
       <curve name="/quad/rotor_commands/rotor2/effort" color="#d62728"/>
       <curve name="/quad/rotor_commands/rotor3/effort" color="#2ca02c"/>
       <curve name="/quad/rotor_commands/rotor4/effort" color="#ff7f0e"/>
      </plot>
     </DockArea>
     <DockArea name="estimated input fault d_i [N]">
      <plot mode="TimeSeries" style="Lines" flip_x="false" flip_y="false">
       <range left="0" right="10" bottom="-1" top="1"/>
       <limitY/>
       <curve name="/quad/fdd/residuals/rotor1/effort" color="#1f77b4"/>
       <curve name="/quad/fdd/residuals/rotor2/effort" color="#d62728"/>
       <curve name="/quad/fdd/residuals/rotor3/effort" color="#2ca02c"/>
       <curve name="/quad/fdd/residuals/rotor4/effort" color="#ff7f0e"/>
      </plot>
     </DockArea>
    </DockSplitter>
   </Container>
  </Tab>
  <Tab tab_name="mode" containers="1">
   <Container>
    <DockSplitter orientation="-" sizes="0.500000;0.500000" count="2">
     <DockArea name="controller index, fallback, saturated demands">
      <plot mode="TimeSeries" style="Lines" flip_x="false" flip_y="false">
       <range left="0" right="10" bottom="-1" top="1"/>
       <limitY/>
       <curve name="/quad/control/controller/data" color="#1f77b4"/>
       <curve name="/quad/control/fallback/data" color="#d62728"/>
       <curve name="/quad/control/saturated/data" color="#2ca02c"/>
      </plot>
     </DockArea>
     <DockArea name="thrust reference u_f [N]">
      <plot mode="TimeSeries" style="Lines" flip_x="false" flip_y="false">
       <range left="0" right="10" bottom="-1" top="1"/>
       <limitY/>
       <curve name="/quad/control/thrust_reference/data" color="#1f77b4"/>
       <curve name="/quad/control/state/thrust_ref/position" color="#d62728"/>
      </plot>
     </DockArea>
    </DockSplitter>
   </Container>
  </Tab>
  <currentTabIndex index="0"/>
 </tabbed_widget>
 <use_relative_time_offset enabled="1"/>
 <previouslyLoaded_Datafiles/>
 <customMathEquations/>
 <snippets/>
</root>
