<?xml version="1.0" encoding="UTF-8"?>
<HTMLQuestion xmlns="http://mechanicalturk.amazonaws.com/AWSMechanicalTurkDataSchemas/2011-11-11/HTMLQuestion.xsd">
  <HTMLContent><![CDATA[
{{document}}
]]></HTMLContent>
  <FrameHeight>{{frame_height}}</FrameHeight>
</HTMLQuestion>
