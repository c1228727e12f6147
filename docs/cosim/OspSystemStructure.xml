<?xml version="1.0" encoding="UTF-8"?>
<OspSystemStructure xmlns="http://opensimulationplatform.com/MSMI/OSPSystemStructure" version="0.1">
  <StartTime>0.0</StartTime>
  <BaseStepSize>0.25</BaseStepSize>
  <Algorithm>fixedStep</Algorithm>
  <Simulators>
    <Simulator name="rhc" source="rhc.fmu" stepSize="0.25"/>
    <Simulator name="ship" source="RrsShip.fmu" stepSize="0.25">
      <InitialValues>
        <InitialValue variable="scenario"><String value="A"/></InitialValue>
        <InitialValue variable="seed"><Integer value="0"/></InitialValue>
        <InitialValue variable="vessel"><String value=""/></InitialValue>
        <InitialValue variable="speed"><Real value="0.0"/></InitialValue>
      </InitialValues>
    </Simulator>
  </Simulators>
  <Connections>
    <VariableConnection>
      <Variable simulator="ship" name="p"/>
      <Variable simulator="rhc" name="p"/>
    </VariableConnection>
    <VariableConnection>
      <Variable simulator="ship" name="r"/>
      <Variable simulator="rhc" name="r"/>
    </VariableConnection>
    <VariableConnection>
      <Variable simulator="ship" name="phi"/>
      <Variable simulator="rhc" name="phi"/>
    </VariableConnection>
    <VariableConnection>
      <Variable simulator="ship" name="psi"/>
      <Variable simulator="rhc" name="psi"/>
    </VariableConnection>
    <VariableConnection>
      <Variable simulator="ship" name="measurement_valid"/>
      <Variable simulator="rhc" name="measurement_valid"/>
    </VariableConnection>
    <VariableConnection>
      <Variable simulator="rhc" name="rudder_command"/>
      <Variable simulator="ship" name="rudder_command"/>
    </VariableConnection>
  </Connections>
</OspSystemStructure>
