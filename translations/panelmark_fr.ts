<?xml version="1.0" encoding="utf-8"?>
<!DOCTYPE TS>
<TS version="2.1" language="fr_FR" sourcelanguage="en">
<context>
    <name>pm::gui::CameraView</name>
    <message>
        <location filename="../gui/camera_view.cpp" line="59"/>
        <source>no frame</source>
        <translation>aucune image</translation>
    </message>
</context>
<context>
    <name>pm::gui::MainWindow</name>
    <message>
        <location filename="../gui/main_window.cpp" line="45"/>
        <source>Waiting for a panel</source>
        <translation>En attente d'une pièce</translation>
    </message>
    <message>
        <location filename="../gui/main_window.cpp" line="46"/>
        <source>Panel detected, MFs re-initialized</source>
        <translation>Pièce détectée, MF réinitialisées</translation>
    </message>
    <message>
        <location filename="../gui/main_window.cpp" line="47"/>
        <source>Tracking</source>
        <translation>Suivi</translation>
    </message>
    <message>
        <location filename="../gui/main_window.cpp" line="48"/>
        <source>Frame skipped</source>
        <translation>Image ignorée</translation>
    </message>
    <message>
        <location filename="../gui/main_window.cpp" line="75"/>
        <source>Panelmark — tracking and marking station</source>
        <translation>Panelmark — poste de suivi et de marquage</translation>
    </message>
    <message>
        <location filename="../gui/main_window.cpp" line="81"/>
        <source>station store folder</source>
        <translation>dossier de la base du poste</translation>
    </message>
    <message>
        <location filename="../gui/main_window.cpp" line="83"/>
        <source>recording (dataset folder)</source>
        <translation>enregistrement (dossier de données)</translation>
    </message>
    <message>
        <location filename="../gui/main_window.cpp" line="86"/>
        <source>Supervision</source>
        <translation>Supervision</translation>
    </message>
    <message>
        <location filename="../gui/main_window.cpp" line="88"/>
        <source>Coarse and fine supervision of the tracker (thesis 5.4). Off = plain pyramidal LK, for comparison only.</source>
        <translation>Supervision grossière et fine du suivi (thèse 5.4). Désactivée = LK pyramidal seul, pour comparaison uniquement.</translation>
    </message>
    <message>
        <location filename="../gui/main_window.cpp" line="90"/>
        <source>Store…</source>
        <translation>Base…</translation>
    </message>
    <message>
        <location filename="../gui/main_window.cpp" line="91"/>
        <source>Recording…</source>
        <translation>Enregistrement…</translation>
    </message>
    <message>
        <location filename="../gui/main_window.cpp" line="92"/>
        <source>Start tracking</source>
        <translation>Démarrer le suivi</translation>
    </message>
    <message>
        <location filename="../gui/main_window.cpp" line="93"/>
        <source>Stop</source>
        <translation>Arrêter</translation>
    </message>
    <message>
        <location filename="../gui/main_window.cpp" line="94"/>
        <source>Store:</source>
        <translation>Base :</translation>
    </message>
    <message>
        <location filename="../gui/main_window.cpp" line="97"/>
        <source>Panel type:</source>
        <translation>Type de pièce :</translation>
    </message>
    <message>
        <location filename="../gui/main_window.cpp" line="99"/>
        <source>Recording:</source>
        <translation>Enregistrement :</translation>
    </message>
    <message>
        <location filename="../gui/main_window.cpp" line="108"/>
        <source>CamL</source>
        <translation>CamG</translation>
    </message>
    <message>
        <location filename="../gui/main_window.cpp" line="109"/>
        <source>CamR</source>
        <translation>CamD</translation>
    </message>
    <message>
        <location filename="../gui/main_window.cpp" line="115"/>
        <source>3D view</source>
        <translation>Vue 3D</translation>
    </message>
    <message>
        <location filename="../gui/main_window.cpp" line="117"/>
        <source>Frame</source>
        <translation>Image</translation>
    </message>
    <message>
        <location filename="../gui/main_window.cpp" line="117"/>
        <source>Event</source>
        <translation>Événement</translation>
    </message>
    <message>
        <location filename="../gui/main_window.cpp" line="117"/>
        <source>View</source>
        <translation>Vue</translation>
    </message>
    <message>
        <location filename="../gui/main_window.cpp" line="117"/>
        <source>MF</source>
        <translation>MF</translation>
    </message>
    <message>
        <location filename="../gui/main_window.cpp" line="120"/>
        <source>Supervision events</source>
        <translation>Événements de supervision</translation>
    </message>
    <message>
        <location filename="../gui/main_window.cpp" line="122"/>
        <source>inter-frame translation (mm)</source>
        <translation>translation entre images (mm)</translation>
    </message>
    <message>
        <location filename="../gui/main_window.cpp" line="126"/>
        <source>Panel motion per frame</source>
        <translation>Mouvement de la pièce par image</translation>
    </message>
    <message>
        <location filename="../gui/main_window.cpp" line="129"/>
        <source>Plots</source>
        <translation>Courbes</translation>
    </message>
    <message>
        <location filename="../gui/main_window.cpp" line="132"/>
        <source>Run</source>
        <translation>Passage</translation>
    </message>
    <message>
        <location filename="../gui/main_window.cpp" line="132"/>
        <source>Panel type</source>
        <translation>Type de pièce</translation>
    </message>
    <message>
        <location filename="../gui/main_window.cpp" line="132"/>
        <source>Started</source>
        <translation>Début</translation>
    </message>
    <message>
        <location filename="../gui/main_window.cpp" line="132"/>
        <source>Status</source>
        <translation>État</translation>
    </message>
    <message>
        <location filename="../gui/main_window.cpp" line="132"/>
        <location filename="../gui/main_window.cpp" line="160"/>
        <location filename="../gui/main_window.cpp" line="170"/>
        <source>Recording</source>
        <translation>Enregistrement</translation>
    </message>
    <message>
        <location filename="../gui/main_window.cpp" line="132"/>
        <source>Summary</source>
        <translation>Résumé</translation>
    </message>
    <message>
        <location filename="../gui/main_window.cpp" line="136"/>
        <source>Past runs</source>
        <translation>Passages précédents</translation>
    </message>
    <message>
        <location filename="../gui/main_window.cpp" line="138"/>
        <source>Alarms</source>
        <translation>Alarmes</translation>
    </message>
    <message>
        <location filename="../gui/main_window.cpp" line="154"/>
        <source>&amp;File</source>
        <translation>&amp;Fichier</translation>
    </message>
    <message>
        <location filename="../gui/main_window.cpp" line="155"/>
        <source>Open &amp;store…</source>
        <translation>Ouvrir la &amp;base…</translation>
    </message>
    <message>
        <location filename="../gui/main_window.cpp" line="156"/>
        <location filename="../gui/main_window.cpp" line="166"/>
        <source>Station store</source>
        <translation>Base du poste</translation>
    </message>
    <message>
        <location filename="../gui/main_window.cpp" line="159"/>
        <source>Open &amp;recording…</source>
        <translation>Ouvrir un &amp;enregistrement…</translation>
    </message>
    <message>
        <location filename="../gui/main_window.cpp" line="164"/>
        <source>&amp;Quit</source>
        <translation>&amp;Quitter</translation>
    </message>
    <message>
        <location filename="../gui/main_window.cpp" line="245"/>
        <source>Run %1: %2 frames</source>
        <translation>Passage %1 : %2 images</translation>
    </message>
    <message>
        <location filename="../gui/main_window.cpp" line="258"/>
        <source>No panel type selected: open a store that has one (panelmark setup).</source>
        <translation>Aucun type de pièce choisi : ouvrez une base qui en contient un (panelmark setup).</translation>
    </message>
    <message>
        <location filename="../gui/main_window.cpp" line="259"/>
        <source>No recording selected.</source>
        <translation>Aucun enregistrement choisi.</translation>
    </message>
    <message>
        <location filename="../gui/main_window.cpp" line="264"/>
        <source>Starting…</source>
        <translation>Démarrage…</translation>
    </message>
    <message>
        <location filename="../gui/main_window.cpp" line="272"/>
        <source>Stopping after the current frame…</source>
        <translation>Arrêt après l'image en cours…</translation>
    </message>
    <message>
        <location filename="../gui/main_window.cpp" line="296"/>
        <source>CamL — frame %1 — %2</source>
        <translation>CamG — image %1 — %2</translation>
    </message>
    <message>
        <location filename="../gui/main_window.cpp" line="298"/>
        <source>CamR — frame %1 — %2</source>
        <translation>CamD — image %1 — %2</translation>
    </message>
    <message>
        <location filename="../gui/main_window.cpp" line="299"/>
        <source>Frame %1 of %2: %3</source>
        <translation>Image %1 sur %2 : %3</translation>
    </message>
    <message>
        <location filename="../gui/main_window.cpp" line="302"/>
        <source>Frame %1 skipped: %2</source>
        <translation>Image %1 ignorée : %2</translation>
    </message>
    <message>
        <location filename="../gui/main_window.cpp" line="329"/>
        <source>Run %1 %2: %3 frames processed and stored</source>
        <translation>Passage %1 %2 : %3 images traitées et enregistrées</translation>
    </message>
    <message>
        <location filename="../gui/main_window.cpp" line="336"/>
        <source>Run failed</source>
        <translation>Échec du passage</translation>
    </message>
</context>
</TS>
