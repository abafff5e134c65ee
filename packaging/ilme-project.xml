<?xml version="1.0" encoding="UTF-8"?>
<!-- The MIME type of Ilme project files (docs/formats.md, "Project file"): JSON whose "format"
     is "ilme-project". Installed to share/mime/packages; the desktop entry opens it. -->
<mime-info xmlns="http://www.freedesktop.org/standards/shared-mime-info">
  <mime-type type="application/x-ilme-project">
    <comment>Ilme project</comment>
    <sub-class-of type="application/json"/>
    <icon name="ilme"/>
    <magic priority="80">
      <match type="string" value="&quot;format&quot;: &quot;ilme-project&quot;" offset="0:4096"/>
      <match type="string" value="&quot;format&quot;:&quot;ilme-project&quot;" offset="0:4096"/>
    </magic>
    <glob pattern="*.ilme.json" weight="60"/>
  </mime-type>
</mime-info>
