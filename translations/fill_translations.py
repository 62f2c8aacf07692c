#!/usr/bin/env python3
"""Fills the French and German .ts files from the glossary below (run after lupdate).

Usage: /usr/lib/qt6/bin/lupdate -I . gui -ts translations/panelmark_fr.ts translations/panelmark_de.ts \
           -source-language en -no-obsolete && python3 translations/fill_translations.py
A source text missing from the glossary stays "unfinished" and is listed on stderr.
"""
import html
import re
import sys
from pathlib import Path

GLOSSARY = {
    "no frame": ("aucune image", "kein Bild"),
    "Waiting for a panel": ("En attente d'une pièce", "Warte auf ein Bauteil"),
    "Panel detected, MFs re-initialized": ("Pièce détectée, MF réinitialisées", "Bauteil erkannt, MF neu initialisiert"),
    "Tracking": ("Suivi", "Verfolgung"),
    "Frame skipped": ("Image ignorée", "Bild übersprungen"),
    "Panelmark — tracking and marking station": ("Panelmark — poste de suivi et de marquage", "Panelmark — Verfolgungs- und Markierstation"),
    "station store folder": ("dossier de la base du poste", "Ordner des Stationsspeichers"),
    "recording (dataset folder)": ("enregistrement (dossier de données)", "Aufnahme (Datensatzordner)"),
    "Supervision": ("Supervision", "Überwachung"),
    "Coarse and fine supervision of the tracker (thesis 5.4). Off = plain pyramidal LK, for comparison only.":
        ("Supervision grossière et fine du suivi (thèse 5.4). Désactivée = LK pyramidal seul, pour comparaison uniquement.",
         "Grobe und feine Überwachung der Verfolgung (Dissertation 5.4). Aus = reines pyramidales LK, nur zum Vergleich."),
    "Store…": ("Base…", "Speicher…"),
    "Recording…": ("Enregistrement…", "Aufnahme…"),
    "Start tracking": ("Démarrer le suivi", "Verfolgung starten"),
    "Stop": ("Arrêter", "Anhalten"),
    "Store:": ("Base :", "Speicher:"),
    "Panel type:": ("Type de pièce :", "Bauteiltyp:"),
    "Recording:": ("Enregistrement :", "Aufnahme:"),
    "CamL": ("CamG", "KamL"),
    "CamR": ("CamD", "KamR"),
    "3D view": ("Vue 3D", "3D-Ansicht"),
    "Frame": ("Image", "Bild"),
    "Event": ("Événement", "Ereignis"),
    "View": ("Vue", "Ansicht"),
    "MF": ("MF", "MF"),
    "Supervision events": ("Événements de supervision", "Überwachungsereignisse"),
    "inter-frame translation (mm)": ("translation entre images (mm)", "Translation zwischen Bildern (mm)"),
    "Panel motion per frame": ("Mouvement de la pièce par image", "Bauteilbewegung pro Bild"),
    "Plots": ("Courbes", "Diagramme"),
    "Run": ("Passage", "Lauf"),
    "Panel type": ("Type de pièce", "Bauteiltyp"),
    "Started": ("Début", "Beginn"),
    "Status": ("État", "Status"),
    "Recording": ("Enregistrement", "Aufnahme"),
    "Summary": ("Résumé", "Zusammenfassung"),
    "Past runs": ("Passages précédents", "Frühere Läufe"),
    "Alarms": ("Alarmes", "Alarme"),
    "&File": ("&Fichier", "&Datei"),
    "Open &store…": ("Ouvrir la &base…", "&Speicher öffnen…"),
    "Station store": ("Base du poste", "Stationsspeicher"),
    "Open &recording…": ("Ouvrir un &enregistrement…", "&Aufnahme öffnen…"),
    "&Quit": ("&Quitter", "&Beenden"),
    "Run %1: %2 frames": ("Passage %1 : %2 images", "Lauf %1: %2 Bilder"),
    "No panel type selected: open a store that has one (panelmark setup).":
        ("Aucun type de pièce choisi : ouvrez une base qui en contient un (panelmark setup).",
         "Kein Bauteiltyp gewählt: Öffnen Sie einen Speicher, der einen enthält (panelmark setup)."),
    "No recording selected.": ("Aucun enregistrement choisi.", "Keine Aufnahme gewählt."),
    "Starting…": ("Démarrage…", "Start…"),
    "Stopping after the current frame…": ("Arrêt après l'image en cours…", "Anhalten nach dem aktuellen Bild…"),
    "CamL — frame %1 — %2": ("CamG — image %1 — %2", "KamL — Bild %1 — %2"),
    "CamR — frame %1 — %2": ("CamD — image %1 — %2", "KamR — Bild %1 — %2"),
    "Frame %1 of %2: %3": ("Image %1 sur %2 : %3", "Bild %1 von %2: %3"),
    "Frame %1 skipped: %2": ("Image %1 ignorée : %2", "Bild %1 übersprungen: %2"),
    "Run %1 %2: %3 frames processed and stored": ("Passage %1 %2 : %3 images traitées et enregistrées",
                                                   "Lauf %1 %2: %3 Bilder verarbeitet und gespeichert"),
    "Run failed": ("Échec du passage", "Lauf fehlgeschlagen"),
}

def fill(path: Path, column: int) -> int:
    text = path.read_text(encoding="utf-8")
    missing = 0

    def repl(m):
        nonlocal missing
        source = html.unescape(m.group(1))
        if source not in GLOSSARY:
            missing += 1
            print(f"{path.name}: no translation for {source!r}", file=sys.stderr)
            return m.group(0)
        return (f"<source>{m.group(1)}</source>\n        <translation>"
                f"{html.escape(GLOSSARY[source][column], quote=False)}</translation>")

    text = re.sub(r"<source>(.*?)</source>\s*<translation[^>]*>.*?</translation>", repl, text, flags=re.S)
    path.write_text(text, encoding="utf-8")
    return missing

here = Path(__file__).resolve().parent
bad = fill(here / "panelmark_fr.ts", 0) + fill(here / "panelmark_de.ts", 1)
sys.exit(1 if bad else 0)
