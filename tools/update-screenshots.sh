#!/bin/sh
# Refreshes the README's pictures of the window and its panels (assets/screenshots/) from the
# app running on the twin under Qt's offscreen platform. Run from the repository root after a
# build.
set -e
mkdir -p assets/screenshots
BALLPLATE_SCREENSHOTS="$(pwd)/assets/screenshots" QT_QPA_PLATFORM=offscreen \
  build/tests/gui_tests writesPanelScreenshots wizardCalibratesOnRenderedViews
BALLPLATE_SCREENSHOTS="$(pwd)/assets/screenshots" QT_QPA_PLATFORM=offscreen \
  build/tests/gui_layout_tests theDefaultLayoutFitsEachScreen
