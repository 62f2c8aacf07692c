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
        <location filename="../gui/main_window.cpp" line="46"/>
        <source>Waiting for a panel</source>
        <translation>Warte auf ein Bauteil</translation>
    </message>
    <message>
        <location filename="../gui/main_window.cpp" line="47"/>
        <source>Panel detected, MFs re-initialized</source>
        <translation>Bauteil erkannt, MF neu initialisiert</translation>
    </message>
    <message>
        <location filename="../gui/main_window.cpp" line="48"/>
        <source>Tracking</source>
        <translation>Verfolgung</translation>
    </message>
    <message>
        <location filename="../gui/main_window.cpp" line="49"/>
        <source>Frame skipped</source>
        <translation>Bild übersprungen</translation>
    </message>
    <message>
        <location filename="../gui/main_window.cpp" line="76"/>
        <source>Panelmark — tracking and marking station</source>
        <translation>Panelmark — Verfolgungs- und Markierstation</translation>
    </message>
    <message>
        <location filename="../gui/main_window.cpp" line="82"/>
        <source>station store folder</source>
        <translation>Ordner des Stationsspeichers</translation>
    </message>
    <message>
        <location filename="../gui/main_window.cpp" line="84"/>
        <source>recording (dataset folder)</source>
        <translation>Aufnahme (Datensatzordner)</translation>
    </message>
    <message>
        <location filename="../gui/main_window.cpp" line="87"/>
        <source>Supervision</source>
        <translation>Überwachung</translation>
    </message>
    <message>
        <location filename="../gui/main_window.cpp" line="89"/>
        <source>Coarse and fine supervision of the tracker (thesis 5.4). Off = plain pyramidal LK, for comparison only.</source>
        <translation>Grobe und feine Überwachung der Verfolgung (Dissertation 5.4). Aus = reines pyramidales LK, nur zum Vergleich.</translation>
    </message>
    <message>
        <location filename="../gui/main_window.cpp" line="91"/>
        <source>Store…</source>
        <translation>Speicher…</translation>
    </message>
    <message>
        <location filename="../gui/main_window.cpp" line="92"/>
        <source>Recording…</source>
        <translation>Aufnahme…</translation>
    </message>
    <message>
        <location filename="../gui/main_window.cpp" line="93"/>
        <source>Start tracking</source>
        <translation>Verfolgung starten</translation>
    </message>
    <message>
        <location filename="../gui/main_window.cpp" line="94"/>
        <source>Stop</source>
        <translation>Anhalten</translation>
    </message>
    <message>
        <location filename="../gui/main_window.cpp" line="95"/>
        <source>Store:</source>
        <translation>Speicher:</translation>
    </message>
    <message>
        <location filename="../gui/main_window.cpp" line="98"/>
        <source>Panel type:</source>
        <translation>Bauteiltyp:</translation>
    </message>
    <message>
        <location filename="../gui/main_window.cpp" line="100"/>
        <source>Recording:</source>
        <translation>Aufnahme:</translation>
    </message>
    <message>
        <location filename="../gui/main_window.cpp" line="109"/>
        <source>CamL</source>
        <translation>KamL</translation>
    </message>
    <message>
        <location filename="../gui/main_window.cpp" line="110"/>
        <source>CamR</source>
        <translation>KamR</translation>
    </message>
    <message>
        <location filename="../gui/main_window.cpp" line="116"/>
        <source>3D view</source>
        <translation>3D-Ansicht</translation>
    </message>
    <message>
        <location filename="../gui/main_window.cpp" line="118"/>
        <source>Frame</source>
        <translation>Bild</translation>
    </message>
    <message>
        <location filename="../gui/main_window.cpp" line="118"/>
        <source>Event</source>
        <translation>Ereignis</translation>
    </message>
    <message>
        <location filename="../gui/main_window.cpp" line="118"/>
        <source>View</source>
        <translation>Ansicht</translation>
    </message>
    <message>
        <location filename="../gui/main_window.cpp" line="118"/>
        <source>MF</source>
        <translation>MF</translation>
    </message>
    <message>
        <location filename="../gui/main_window.cpp" line="118"/>
        <source>Detail</source>
        <translation>Detail</translation>
    </message>
    <message>
        <location filename="../gui/main_window.cpp" line="121"/>
        <source>Supervision events</source>
        <translation>Überwachungsereignisse</translation>
    </message>
    <message>
        <location filename="../gui/main_window.cpp" line="123"/>
        <source>inter-frame translation (mm)</source>
        <translation>Translation zwischen Bildern (mm)</translation>
    </message>
    <message>
        <location filename="../gui/main_window.cpp" line="127"/>
        <source>Panel motion per frame</source>
        <translation>Bauteilbewegung pro Bild</translation>
    </message>
    <message>
        <location filename="../gui/main_window.cpp" line="130"/>
        <source>Plots</source>
        <translation>Diagramme</translation>
    </message>
    <message>
        <location filename="../gui/main_window.cpp" line="133"/>
        <source>Run</source>
        <translation>Lauf</translation>
    </message>
    <message>
        <location filename="../gui/main_window.cpp" line="133"/>
        <source>Panel type</source>
        <translation>Bauteiltyp</translation>
    </message>
    <message>
        <location filename="../gui/main_window.cpp" line="133"/>
        <source>Started</source>
        <translation>Beginn</translation>
    </message>
    <message>
        <location filename="../gui/main_window.cpp" line="133"/>
        <source>Status</source>
        <translation>Status</translation>
    </message>
    <message>
        <location filename="../gui/main_window.cpp" line="133"/>
        <location filename="../gui/main_window.cpp" line="177"/>
        <location filename="../gui/main_window.cpp" line="187"/>
        <source>Recording</source>
        <translation>Aufnahme</translation>
    </message>
    <message>
        <location filename="../gui/main_window.cpp" line="133"/>
        <source>Summary</source>
        <translation>Zusammenfassung</translation>
    </message>
    <message>
        <location filename="../gui/main_window.cpp" line="137"/>
        <source>Past runs</source>
        <translation>Frühere Läufe</translation>
    </message>
    <message>
        <location filename="../gui/main_window.cpp" line="139"/>
        <source>Alarms</source>
        <translation>Alarme</translation>
    </message>
    <message>
        <location filename="../gui/main_window.cpp" line="147"/>
        <source>Frame of the past run under review (double-click a run in Past runs)</source>
        <translation>Bild des geprüften Laufs (Doppelklick auf einen Lauf in Frühere Läufe)</translation>
    </message>
    <message>
        <location filename="../gui/main_window.cpp" line="148"/>
        <source>Review frame:</source>
        <translation>Prüfbild:</translation>
    </message>
    <message>
        <location filename="../gui/main_window.cpp" line="171"/>
        <source>&amp;File</source>
        <translation>&amp;Datei</translation>
    </message>
    <message>
        <location filename="../gui/main_window.cpp" line="172"/>
        <source>Open &amp;store…</source>
        <translation>&amp;Speicher öffnen…</translation>
    </message>
    <message>
        <location filename="../gui/main_window.cpp" line="173"/>
        <location filename="../gui/main_window.cpp" line="183"/>
        <source>Station store</source>
        <translation>Stationsspeicher</translation>
    </message>
    <message>
        <location filename="../gui/main_window.cpp" line="176"/>
        <source>Open &amp;recording…</source>
        <translation>&amp;Aufnahme öffnen…</translation>
    </message>
    <message>
        <location filename="../gui/main_window.cpp" line="181"/>
        <source>&amp;Quit</source>
        <translation>&amp;Beenden</translation>
    </message>
    <message>
        <location filename="../gui/main_window.cpp" line="285"/>
        <source>Run %1: its recording cannot be read, the review shows the stored MFs without images: %2</source>
        <translation>Lauf %1: Seine Aufnahme ist nicht lesbar, die Prüfung zeigt die gespeicherten MFs ohne Bilder: %2</translation>
    </message>
    <message>
        <location filename="../gui/main_window.cpp" line="287"/>
        <source>Run %1: %2 frames</source>
        <translation>Lauf %1: %2 Bilder</translation>
    </message>
    <message>
        <location filename="../gui/main_window.cpp" line="328"/>
        <source>CamL — run %1 — frame %2 — %3</source>
        <translation>KamL — Lauf %1 — Bild %2 — %3</translation>
    </message>
    <message>
        <location filename="../gui/main_window.cpp" line="330"/>
        <source>CamR — run %1 — frame %2 — %3</source>
        <translation>KamR — Lauf %1 — Bild %2 — %3</translation>
    </message>
    <message>
        <location filename="../gui/main_window.cpp" line="343"/>
        <source>No panel type selected: open a store that has one (panelmark setup).</source>
        <translation>Kein Bauteiltyp gewählt: Öffnen Sie einen Speicher, der einen enthält (panelmark setup).</translation>
    </message>
    <message>
        <location filename="../gui/main_window.cpp" line="344"/>
        <source>No recording selected.</source>
        <translation>Keine Aufnahme gewählt.</translation>
    </message>
    <message>
        <location filename="../gui/main_window.cpp" line="353"/>
        <source>Starting…</source>
        <translation>Start…</translation>
    </message>
    <message>
        <location filename="../gui/main_window.cpp" line="361"/>
        <source>Stopping after the current frame…</source>
        <translation>Anhalten nach dem aktuellen Bild…</translation>
    </message>
    <message>
        <location filename="../gui/main_window.cpp" line="385"/>
        <source>CamL — frame %1 — %2</source>
        <translation>KamL — Bild %1 — %2</translation>
    </message>
    <message>
        <location filename="../gui/main_window.cpp" line="387"/>
        <source>CamR — frame %1 — %2</source>
        <translation>KamR — Bild %1 — %2</translation>
    </message>
    <message>
        <location filename="../gui/main_window.cpp" line="388"/>
        <source>Frame %1 of %2: %3</source>
        <translation>Bild %1 von %2: %3</translation>
    </message>
    <message>
        <location filename="../gui/main_window.cpp" line="391"/>
        <source>Frame %1 skipped: %2</source>
        <translation>Bild %1 übersprungen: %2</translation>
    </message>
    <message>
        <location filename="../gui/main_window.cpp" line="427"/>
        <source>Run %1 %2: %3 frames processed and stored</source>
        <translation>Lauf %1 %2: %3 Bilder verarbeitet und gespeichert</translation>
    </message>
    <message>
        <location filename="../gui/main_window.cpp" line="434"/>
        <source>Run failed</source>
        <translation>Lauf fehlgeschlagen</translation>
    </message>
</context>
</TS>
