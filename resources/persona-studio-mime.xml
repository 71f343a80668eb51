<?xml version="1.0" encoding="UTF-8"?>
<!-- The studio's workspace file (an SQLite store), named in persona-studio.desktop. -->
<mime-info xmlns="http://www.freedesktop.org/standards/shared-mime-info">
  <mime-type type="application/x-persona-workspace">
    <comment>Persona Studio workspace</comment>
    <sub-class-of type="application/vnd.sqlite3"/>
    <generic-icon name="persona-studio"/>
    <glob pattern="*.persona-ws"/>
  </mime-type>
</mime-info>
