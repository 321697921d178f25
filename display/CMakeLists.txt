# Three targets, so that what needs no GL links none (docs/architecture.md):
#   layout/       what each stimulus lights on each layer and what that really
#                 shows, the direct display, the decoder, text screens and frame
#                 images: pure (OpenImageIO only, to draw text and write PNGs).
#                 The studies and the direct display use it.
#   presenters/   OpenGL offscreen (EGL) and in GLFW windows, the keypad, the
#                 person at the device, the observer that looks through the
#                 display.
#   calibration/  photometer readings and the transfer-curve fits (Ceres).
add_subdirectory(layout)
add_subdirectory(presenters)
add_subdirectory(calibration)
