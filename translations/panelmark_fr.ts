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
        <location filename="../gui/main_window.cpp" line="46"/>
        <source>Waiting for a panel</source>
        <translation>En attente d&apos;une pièce</translation>
    </message>
    <message>
        <location filename="../gui/main_window.cpp" line="47"/>
        <source>Panel detected, MFs re-initialized</source>
        <translation>Pièce détectée, MF réinitialisées</translation>
    </message>
    <message>
        <location filename="../gui/main_window.cpp" line="48"/>
        <source>Tracking</source>
        <translation>Suivi</translation>
    </message>
    <message>
        <location filename="../gui/main_window.cpp" line="49"/>
        <source>Frame skipped</source>
        <translation>Image ignorée</translation>
    </message>
    <message>
        <location filename="../gui/main_window.cpp" line="76"/>
        <source>Panelmark — tracking and marking station</source>
        <translation>Panelmark — poste de suivi et de marquage</translation>
    </message>
    <message>
        <location filename="../gui/main_window.cpp" line="82"/>
        <source>station store folder</source>
        <translation>dossier de la base du poste</translation>
    </message>
    <message>
        <location filename="../gui/main_window.cpp" line="84"/>
        <source>recording (dataset folder)</source>
        <translation>enregistrement (dossier de données)</translation>
    </message>
    <message>
        <location filename="../gui/main_window.cpp" line="87"/>
        <source>Supervision</source>
        <translation>Supervision</translation>
    </message>
    <message>
        <location filename="../gui/main_window.cpp" line="89"/>
        <source>Coarse and fine supervision of the tracker (thesis 5.4). Off = plain pyramidal LK, for comparison only.</source>
        <translation>Supervision grossière et fine du suivi (thèse 5.4). Désactivée = LK pyramidal seul, pour comparaison uniquement.</translation>
    </message>
    <message>
        <location filename="../gui/main_window.cpp" line="91"/>
        <source>Store…</source>
        <translation>Base…</translation>
    </message>
    <message>
        <location filename="../gui/main_window.cpp" line="92"/>
        <source>Recording…</source>
        <translation>Enregistrement…</translation>
    </message>
    <message>
        <location filename="../gui/main_window.cpp" line="93"/>
        <source>Start tracking</source>
        <translation>Démarrer le suivi</translation>
    </message>
    <message>
        <location filename="../gui/main_window.cpp" line="94"/>
        <source>Stop</source>
        <translation>Arrêter</translation>
    </message>
    <message>
        <location filename="../gui/main_window.cpp" line="95"/>
        <source>Store:</source>
        <translation>Base :</translation>
    </message>
    <message>
        <location filename="../gui/main_window.cpp" line="98"/>
        <source>Panel type:</source>
        <translation>Type de pièce :</translation>
    </message>
    <message>
        <location filename="../gui/main_window.cpp" line="100"/>
        <source>Recording:</source>
        <translation>Enregistrement :</translation>
    </message>
    <message>
        <location filename="../gui/main_window.cpp" line="109"/>
        <source>CamL</source>
        <translation>CamG</translation>
    </message>
    <message>
        <location filename="../gui/main_window.cpp" line="110"/>
        <source>CamR</source>
        <translation>CamD</translation>
    </message>
    <message>
        <location filename="../gui/main_window.cpp" line="116"/>
        <source>3D view</source>
        <translation>Vue 3D</translation>
    </message>
    <message>
        <location filename="../gui/main_window.cpp" line="118"/>
        <source>Frame</source>
        <translation>Image</translation>
    </message>
    <message>
        <location filename="../gui/main_window.cpp" line="118"/>
        <source>Event</source>
        <translation>Événement</translation>
    </message>
    <message>
        <location filename="../gui/main_window.cpp" line="118"/>
        <source>View</source>
        <translation>Vue</translation>
    </message>
    <message>
        <location filename="../gui/main_window.cpp" line="118"/>
        <source>MF</source>
        <translation>MF</translation>
    </message>
    <message>
        <location filename="../gui/main_window.cpp" line="118"/>
        <source>Detail</source>
        <translation>Détail</translation>
    </message>
    <message>
        <location filename="../gui/main_window.cpp" line="121"/>
        <source>Supervision events</source>
        <translation>Événements de supervision</translation>
    </message>
    <message>
        <location filename="../gui/main_window.cpp" line="123"/>
        <source>inter-frame translation (mm)</source>
        <translation>translation entre images (mm)</translation>
    </message>
    <message>
        <location filename="../gui/main_window.cpp" line="127"/>
        <source>Panel motion per frame</source>
        <translation>Mouvement de la pièce par image</translation>
    </message>
    <message>
        <location filename="../gui/main_window.cpp" line="130"/>
        <source>Plots</source>
        <translation>Courbes</translation>
    </message>
    <message>
        <location filename="../gui/main_window.cpp" line="133"/>
        <source>Run</source>
        <translation>Passage</translation>
    </message>
    <message>
        <location filename="../gui/main_window.cpp" line="133"/>
        <source>Panel type</source>
        <translation>Type de pièce</translation>
    </message>
    <message>
        <location filename="../gui/main_window.cpp" line="133"/>
        <source>Started</source>
        <translation>Début</translation>
    </message>
    <message>
        <location filename="../gui/main_window.cpp" line="133"/>
        <source>Status</source>
        <translation>État</translation>
    </message>
    <message>
        <location filename="../gui/main_window.cpp" line="133"/>
        <location filename="../gui/main_window.cpp" line="177"/>
        <location filename="../gui/main_window.cpp" line="187"/>
        <source>Recording</source>
        <translation>Enregistrement</translation>
    </message>
    <message>
        <location filename="../gui/main_window.cpp" line="133"/>
        <source>Summary</source>
        <translation>Résumé</translation>
    </message>
    <message>
        <location filename="../gui/main_window.cpp" line="137"/>
        <source>Past runs</source>
        <translation>Passages précédents</translation>
    </message>
    <message>
        <location filename="../gui/main_window.cpp" line="139"/>
        <source>Alarms</source>
        <translation>Alarmes</translation>
    </message>
    <message>
        <location filename="../gui/main_window.cpp" line="147"/>
        <source>Frame of the past run under review (double-click a run in Past runs)</source>
        <translation>Image du passage en revue (double-cliquez un passage dans Passages précédents)</translation>
    </message>
    <message>
        <location filename="../gui/main_window.cpp" line="148"/>
        <source>Review frame:</source>
        <translation>Image revue :</translation>
    </message>
    <message>
        <location filename="../gui/main_window.cpp" line="171"/>
        <source>&amp;File</source>
        <translation>&amp;Fichier</translation>
    </message>
    <message>
        <location filename="../gui/main_window.cpp" line="172"/>
        <source>Open &amp;store…</source>
        <translation>Ouvrir la &amp;base…</translation>
    </message>
    <message>
        <location filename="../gui/main_window.cpp" line="173"/>
        <location filename="../gui/main_window.cpp" line="183"/>
        <source>Station store</source>
        <translation>Base du poste</translation>
    </message>
    <message>
        <location filename="../gui/main_window.cpp" line="176"/>
        <source>Open &amp;recording…</source>
        <translation>Ouvrir un &amp;enregistrement…</translation>
    </message>
    <message>
        <location filename="../gui/main_window.cpp" line="181"/>
        <source>&amp;Quit</source>
        <translation>&amp;Quitter</translation>
    </message>
    <message>
        <location filename="../gui/main_window.cpp" line="285"/>
        <source>Run %1: its recording cannot be read, the review shows the stored MFs without images: %2</source>
        <translation>Passage %1 : son enregistrement est illisible, la revue montre les MF enregistrées sans images : %2</translation>
    </message>
    <message>
        <location filename="../gui/main_window.cpp" line="287"/>
        <source>Run %1: %2 frames</source>
        <translation>Passage %1 : %2 images</translation>
    </message>
    <message>
        <location filename="../gui/main_window.cpp" line="328"/>
        <source>CamL — run %1 — frame %2 — %3</source>
        <translation>CamG — passage %1 — image %2 — %3</translation>
    </message>
    <message>
        <location filename="../gui/main_window.cpp" line="330"/>
        <source>CamR — run %1 — frame %2 — %3</source>
        <translation>CamD — passage %1 — image %2 — %3</translation>
    </message>
    <message>
        <location filename="../gui/main_window.cpp" line="343"/>
        <source>No panel type selected: open a store that has one (panelmark setup).</source>
        <translation>Aucun type de pièce choisi : ouvrez une base qui en contient un (panelmark setup).</translation>
    </message>
    <message>
        <location filename="../gui/main_window.cpp" line="344"/>
        <source>No recording selected.</source>
        <translation>Aucun enregistrement choisi.</translation>
    </message>
    <message>
        <location filename="../gui/main_window.cpp" line="353"/>
        <source>Starting…</source>
        <translation>Démarrage…</translation>
    </message>
    <message>
        <location filename="../gui/main_window.cpp" line="361"/>
        <source>Stopping after the current frame…</source>
        <translation>Arrêt après l&apos;image en cours…</translation>
    </message>
    <message>
        <location filename="../gui/main_window.cpp" line="385"/>
        <source>CamL — frame %1 — %2</source>
        <translation>CamG — image %1 — %2</translation>
    </message>
    <message>
        <location filename="../gui/main_window.cpp" line="387"/>
        <source>CamR — frame %1 — %2</source>
        <translation>CamD — image %1 — %2</translation>
    </message>
    <message>
        <location filename="../gui/main_window.cpp" line="388"/>
        <source>Frame %1 of %2: %3</source>
        <translation>Image %1 sur %2 : %3</translation>
    </message>
    <message>
        <location filename="../gui/main_window.cpp" line="391"/>
        <source>Frame %1 skipped: %2</source>
        <translation>Image %1 ignorée : %2</translation>
    </message>
    <message>
        <location filename="../gui/main_window.cpp" line="427"/>
        <source>Run %1 %2: %3 frames processed and stored</source>
        <translation>Passage %1 %2 : %3 images traitées et enregistrées</translation>
    </message>
    <message>
        <location filename="../gui/main_window.cpp" line="434"/>
        <source>Run failed</source>
        <translation>Échec du passage</translation>
    </message>
</context>
</TS>
