<?xml version="1.0" encoding="UTF-8"?>
<!-- The scene files' own MIME type (shared-mime-info), so that the desktop
     entry claims them and not every TOML file: files named *.scene.toml, and
     files whose first line is "# raytracer scene" (the shipped scenes' first
     line; file managers that sniff contents find it, those that trust the
     extension alone see application/toml). -->
<mime-info xmlns="http://www.freedesktop.org/standards/shared-mime-info">
  <mime-type type="application/x-raytracer-scene">
    <comment>Raytracer scene</comment>
    <sub-class-of type="application/toml"/>
    <glob pattern="*.scene.toml" weight="60"/>
    <magic priority="80">
      <match type="string" offset="0" value="# raytracer scene"/>
    </magic>
  </mime-type>
</mime-info>
