<?xml version="1.0" encoding="utf-8"?>
<!DOCTYPE TS>
<TS version="2.1" language="de_DE" sourcelanguage="en">
<context>
    <name>pm::gui::CameraView</name>
    <message>
        <location filename="../gui/camera_view.cpp" line="59"/>
        <source>no frame</source>
        <translation>kein Bild</translation>
    </message>
</context>
<context>
    <name>pm::gui::MainWindow</name>
    <message>
        <location filename="../gui/main_window.cpp" line="45"/>
        <source>Waiting for a panel</source>
        <translation>Warte auf ein Bauteil</translation>
    </message>
    <message>
        <location filename="../gui/main_window.cpp" line="46"/>
        <source>Panel detected, MFs re-initialized</source>
        <translation>Bauteil erkannt, MF neu initialisiert</translation>
    </message>
    <message>
        <location filename="../gui/main_window.cpp" line="47"/>
        <source>Tracking</source>
        <translation>Verfolgung</translation>
    </message>
    <message>
        <location filename="../gui/main_window.cpp" line="48"/>
        <source>Frame skipped</source>
        <translation>Bild übersprungen</translation>
    </message>
    <message>
        <location filename="../gui/main_window.cpp" line="75"/>
        <source>Panelmark — tracking and marking station</source>
        <translation>Panelmark — Verfolgungs- und Markierstation</translation>
    </message>
    <message>
        <location filename="../gui/main_window.cpp" line="81"/>
        <source>station store folder</source>
        <translation>Ordner des Stationsspeichers</translation>
    </message>
    <message>
        <location filename="../gui/main_window.cpp" line="83"/>
        <source>recording (dataset folder)</source>
        <translation>Aufnahme (Datensatzordner)</translation>
    </message>
    <message>
        <location filename="../gui/main_window.cpp" line="86"/>
        <source>Supervision</source>
        <translation>Überwachung</translation>
    </message>
    <message>
        <location filename="../gui/main_window.cpp" line="88"/>
        <source>Coarse and fine supervision of the tracker (thesis 5.4). Off = plain pyramidal LK, for comparison only.</source>
        <translation>Grobe und feine Überwachung der Verfolgung (Dissertation 5.4). Aus = reines pyramidales LK, nur zum Vergleich.</translation>
    </message>
    <message>
        <location filename="../gui/main_window.cpp" line="90"/>
        <source>Store…</source>
        <translation>Speicher…</translation>
    </message>
    <message>
        <location filename="../gui/main_window.cpp" line="91"/>
        <source>Recording…</source>
        <translation>Aufnahme…</translation>
    </message>
    <message>
        <location filename="../gui/main_window.cpp" line="92"/>
        <source>Start tracking</source>
        <translation>Verfolgung starten</translation>
    </message>
    <message>
        <location filename="../gui/main_window.cpp" line="93"/>
        <source>Stop</source>
        <translation>Anhalten</translation>
    </message>
    <message>
        <location filename="../gui/main_window.cpp" line="94"/>
        <source>Store:</source>
        <translation>Speicher:</translation>
    </message>
    <message>
        <location filename="../gui/main_window.cpp" line="97"/>
        <source>Panel type:</source>
        <translation>Bauteiltyp:</translation>
    </message>
    <message>
        <location filename="../gui/main_window.cpp" line="99"/>
        <source>Recording:</source>
        <translation>Aufnahme:</translation>
    </message>
    <message>
        <location filename="../gui/main_window.cpp" line="108"/>
        <source>CamL</source>
        <translation>KamL</translation>
    </message>
    <message>
        <location filename="../gui/main_window.cpp" line="109"/>
        <source>CamR</source>
        <translation>KamR</translation>
    </message>
    <message>
        <location filename="../gui/main_window.cpp" line="115"/>
        <source>3D view</source>
        <translation>3D-Ansicht</translation>
    </message>
    <message>
        <location filename="../gui/main_window.cpp" line="117"/>
        <source>Frame</source>
        <translation>Bild</translation>
    </message>
    <message>
        <location filename="../gui/main_window.cpp" line="117"/>
        <source>Event</source>
        <translation>Ereignis</translation>
    </message>
    <message>
        <location filename="../gui/main_window.cpp" line="117"/>
        <source>View</source>
        <translation>Ansicht</translation>
    </message>
    <message>
        <location filename="../gui/main_window.cpp" line="117"/>
        <source>MF</source>
        <translation>MF</translation>
    </message>
    <message>
        <location filename="../gui/main_window.cpp" line="120"/>
        <source>Supervision events</source>
        <translation>Überwachungsereignisse</translation>
    </message>
    <message>
        <location filename="../gui/main_window.cpp" line="122"/>
        <source>inter-frame translation (mm)</source>
        <translation>Translation zwischen Bildern (mm)</translation>
    </message>
    <message>
        <location filename="../gui/main_window.cpp" line="126"/>
        <source>Panel motion per frame</source>
        <translation>Bauteilbewegung pro Bild</translation>
    </message>
    <message>
        <location filename="../gui/main_window.cpp" line="129"/>
        <source>Plots</source>
        <translation>Diagramme</translation>
    </message>
    <message>
        <location filename="../gui/main_window.cpp" line="132"/>
        <source>Run</source>
        <translation>Lauf</translation>
    </message>
    <message>
        <location filename="../gui/main_window.cpp" line="132"/>
        <source>Panel type</source>
        <translation>Bauteiltyp</translation>
    </message>
    <message>
        <location filename="../gui/main_window.cpp" line="132"/>
        <source>Started</source>
        <translation>Beginn</translation>
    </message>
    <message>
        <location filename="../gui/main_window.cpp" line="132"/>
        <source>Status</source>
        <translation>Status</translation>
    </message>
    <message>
        <location filename="../gui/main_window.cpp" line="132"/>
        <location filename="../gui/main_window.cpp" line="160"/>
        <location filename="../gui/main_window.cpp" line="170"/>
        <source>Recording</source>
        <translation>Aufnahme</translation>
    </message>
    <message>
        <location filename="../gui/main_window.cpp" line="132"/>
        <source>Summary</source>
        <translation>Zusammenfassung</translation>
    </message>
    <message>
        <location filename="../gui/main_window.cpp" line="136"/>
        <source>Past runs</source>
        <translation>Frühere Läufe</translation>
    </message>
    <message>
        <location filename="../gui/main_window.cpp" line="138"/>
        <source>Alarms</source>
        <translation>Alarme</translation>
    </message>
    <message>
        <location filename="../gui/main_window.cpp" line="154"/>
        <source>&amp;File</source>
        <translation>&amp;Datei</translation>
    </message>
    <message>
        <location filename="../gui/main_window.cpp" line="155"/>
        <source>Open &amp;store…</source>
        <translation>&amp;Speicher öffnen…</translation>
    </message>
    <message>
        <location filename="../gui/main_window.cpp" line="156"/>
        <location filename="../gui/main_window.cpp" line="166"/>
        <source>Station store</source>
        <translation>Stationsspeicher</translation>
    </message>
    <message>
        <location filename="../gui/main_window.cpp" line="159"/>
        <source>Open &amp;recording…</source>
        <translation>&amp;Aufnahme öffnen…</translation>
    </message>
    <message>
        <location filename="../gui/main_window.cpp" line="164"/>
        <source>&amp;Quit</source>
        <translation>&amp;Beenden</translation>
    </message>
    <message>
        <location filename="../gui/main_window.cpp" line="245"/>
        <source>Run %1: %2 frames</source>
        <translation>Lauf %1: %2 Bilder</translation>
    </message>
    <message>
        <location filename="../gui/main_window.cpp" line="258"/>
        <source>No panel type selected: open a store that has one (panelmark setup).</source>
        <translation>Kein Bauteiltyp gewählt: Öffnen Sie einen Speicher, der einen enthält (panelmark setup).</translation>
    </message>
    <message>
        <location filename="../gui/main_window.cpp" line="259"/>
        <source>No recording selected.</source>
        <translation>Keine Aufnahme gewählt.</translation>
    </message>
    <message>
        <location filename="../gui/main_window.cpp" line="264"/>
        <source>Starting…</source>
        <translation>Start…</translation>
    </message>
    <message>
        <location filename="../gui/main_window.cpp" line="272"/>
        <source>Stopping after the current frame…</source>
        <translation>Anhalten nach dem aktuellen Bild…</translation>
    </message>
    <message>
        <location filename="../gui/main_window.cpp" line="296"/>
        <source>CamL — frame %1 — %2</source>
        <translation>KamL — Bild %1 — %2</translation>
    </message>
    <message>
        <location filename="../gui/main_window.cpp" line="298"/>
        <source>CamR — frame %1 — %2</source>
        <translation>KamR — Bild %1 — %2</translation>
    </message>
    <message>
        <location filename="../gui/main_window.cpp" line="299"/>
        <source>Frame %1 of %2: %3</source>
        <translation>Bild %1 von %2: %3</translation>
    </message>
    <message>
        <location filename="../gui/main_window.cpp" line="302"/>
        <source>Frame %1 skipped: %2</source>
        <translation>Bild %1 übersprungen: %2</translation>
    </message>
    <message>
        <location filename="../gui/main_window.cpp" line="329"/>
        <source>Run %1 %2: %3 frames processed and stored</source>
        <translation>Lauf %1 %2: %3 Bilder verarbeitet und gespeichert</translation>
    </message>
    <message>
        <location filename="../gui/main_window.cpp" line="336"/>
        <source>Run failed</source>
        <translation>Lauf fehlgeschlagen</translation>
    </message>
</context>
</TS>
