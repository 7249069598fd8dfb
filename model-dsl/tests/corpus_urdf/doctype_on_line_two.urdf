<?xml version="1.0"?>
<!DOCTYPE robot [ <!ENTITY len "0.1"> ]>
<robot name="arm">
  <link name="base"/>
</robot>
