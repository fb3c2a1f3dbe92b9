"""Known deviations: the documented ways an implementation computes something other than GL 2.1, each with a
model predicting what it computes, so that a failing case a model predicts is *known* and any other is new.

- scene_models.py: the deviations of the lighting equation by name (``DEVIATIONS``), and Mesa's conditions;
- variants.py: names -> the ``oracle.shading_variant.ShadingVariant`` that computes them, with their terms;
- color_material.py: Mesa's colour-material buffering, which two models (scene and stream) replay;
- stream_models.py: the deviations of the state machine by name (``STREAM_DEVIATIONS``);
- expectations/: which deviations each backend is expected to have (one JSON file per backend) and the loader.

The oracle (``oracle/``) knows none of them: it exposes variation points (``oracle.shading_variant``,
``oracle.glstate.variant``) that the models fill in. Recognising a known case is ``conformance.verdict.known``'s.
"""
