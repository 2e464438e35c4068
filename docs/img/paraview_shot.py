# Renders the last frame of a `bucklebot simulate --vtk` run in ParaView, as docs/VIEWING.md shows:
# the beam coloured by its tension, the microbots as arrows along their headings, the discs as
# spheres of their radius. Run it with ParaView's batch Python (Debian's paraview and
# python3-paraview packages, 5.11), on a virtual display if the machine has none:
#
#   bucklebot simulate scenarios/bucklebot-discs.toml --out /tmp/discs-vtk --vtk --quiet
#   xvfb-run -a pvbatch3.11 docs/img/paraview_shot.py /tmp/discs-vtk/vtk/run0.pvd docs/img/paraview-discs.png
import sys

from paraview.simple import (
    ColorBy,
    GetActiveViewOrCreate,
    GetAnimationScene,
    GetColorTransferFunction,
    GetScalarBar,
    Glyph,
    PVDReader,
    SaveScreenshot,
    Show,
    Threshold,
)

pvd, png = sys.argv[1], sys.argv[2]
reader = PVDReader(FileName=pvd)
scene = GetAnimationScene()
scene.UpdateAnimationUsingDataTimeSteps()
scene.AnimationTime = reader.TimestepValues[-1]

view = GetActiveViewOrCreate("RenderView")
view.ViewSize = [1200, 900]
view.OrientationAxesVisibility = 0
view.UseColorPaletteForBackground = 0
view.Background = [1.0, 1.0, 1.0]


def kind(value):
    """The points (and cells) of one kind: 0 beam, 1 microbot, 2 disc."""
    part = Threshold(Input=reader)
    part.Scalars = ["POINTS", "kind"]
    part.LowerThreshold = value - 0.5
    part.UpperThreshold = value + 0.5
    return part


beam = Show(kind(0), view)
beam.LineWidth = 4.0
ColorBy(beam, ("POINTS", "tension"))
tension = GetColorTransferFunction("tension")
tension.ApplyPreset("Cool to Warm", True)
beam.SetScalarBarVisibility(view, True)
bar = GetScalarBar(tension, view)
bar.Title = "tension n·t (N; < 0 compressed)"
bar.ComponentTitle = ""
bar.TitleColor = bar.LabelColor = [0.1, 0.1, 0.1]
bar.TitleFontSize = bar.LabelFontSize = 18

arrows = Glyph(Input=kind(1), GlyphType="Arrow")
arrows.OrientationArray = ["POINTS", "orientation"]
arrows.ScaleArray = ["POINTS", "No scale array"]
arrows.ScaleFactor = 40.0
shown = Show(arrows, view)
ColorBy(shown, None)
shown.AmbientColor = shown.DiffuseColor = [0.15, 0.39, 0.92]

discs = Glyph(Input=kind(2), GlyphType="Sphere")
discs.ScaleArray = ["POINTS", "radius"]
discs.ScaleFactor = 2.0
discs.GlyphMode = "All Points"
discs.GlyphType.ThetaResolution = discs.GlyphType.PhiResolution = 32
shown = Show(discs, view)
ColorBy(shown, None)
shown.AmbientColor = shown.DiffuseColor = [0.6, 0.62, 0.66]

view.ResetCamera()
SaveScreenshot(png, view, ImageResolution=[1200, 900])
print(png)
