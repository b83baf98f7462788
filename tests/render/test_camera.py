"""The camera pipeline on hand-built frames: exposure settles at its target with the stated lag and
clips beyond its limits, noise has the model's variance at a given signal and gain, a yaw blur smears
an edge by f·ω·t pixels, vignetting follows cos⁴, JPEG is OpenCV's, same seed same bytes."""

import json
import math
from dataclasses import replace
from pathlib import Path

import cv2
import numpy as np
import pytest

from topobench_sim.errors import InputError
from topobench_sim.render.camera import (CameraEffects, CameraPipeline, camera_effects_from_dict, exposure_for,
                                         lens_from_dict, linear_to_srgb, motion_blur, noise_variance, srgb_to_linear)
from topobench_sim.render.lens import Lens, coverage, ray_angles

PINHOLE = Lens("pinhole", 75)
CORRIDOR = Path(__file__).resolve().parents[2] / "tests" / "data" / "corridor" / "ref"
ONLY_EXPOSURE = CameraEffects(motion_blur=False, noise=False, vignetting=0.0, jpeg_quality=0)


def _flat(level: int, w: int = 64, h: int = 48) -> np.ndarray:
    return np.full((h, w, 3), level, np.uint8)


def _linear(img: np.ndarray) -> np.ndarray:
    return srgb_to_linear(img / 255.0)


def test_the_srgb_curves_invert_each_other():
    v = np.linspace(0, 1, 1001)
    np.testing.assert_allclose(linear_to_srgb(srgb_to_linear(v)), v, atol=1e-12)
    assert math.isclose(srgb_to_linear(np.array(0.5)), 0.21404114, rel_tol=1e-7)


def test_a_flat_grey_frame_settles_at_the_target_with_the_stated_lag():
    cam = CameraPipeline(ONLY_EXPOSURE, PINHOLE, 64, 48, seed=0)
    # Frame 0: sRGB 100 is 0.12743 linear; the first frame starts settled: exposure 0.18 / 0.12743.
    out = cam.process(_flat(100), 0, (0, 0, 0), 0.0)
    assert math.isclose(cam.exposure.value, 0.18 / srgb_to_linear(np.array(100 / 255)), rel_tol=1e-5)
    assert math.isclose(cam.exposure.shutter_s, 0.014125, rel_tol=1e-3) and cam.exposure.gain == 1.0
    assert abs(_linear(out).mean() - 0.18) < 0.002
    # Frame 1, half a second later, a brighter room (sRGB 200, 0.57758 linear): the log exposure moves
    # 1 − e^(−0.5 / 0.5) = 63.2% of the way to 0.18 / 0.57758, so the frame comes out too bright.
    out = cam.process(_flat(200), 1, (0.3, 0, 0), 0.5)
    a = 1 - math.exp(-1)
    x0, x_star = 0.18 / srgb_to_linear(np.array(100 / 255)), 0.18 / srgb_to_linear(np.array(200 / 255))
    assert math.isclose(cam.exposure.value, x0 * (x_star / x0) ** a, rel_tol=1e-5)
    assert math.isclose(cam.exposure.value, 0.5432, rel_tol=1e-3)
    assert abs(_linear(out).mean() - 0.5776 * 0.5432) < 0.003
    for k in range(2, 12):
        out = cam.process(_flat(200), k, (0.3, 0, 0), 0.5)
    assert abs(_linear(out).mean() - 0.18) < 0.002  # settled again


def test_beyond_its_limits_the_camera_under_and_over_exposes():
    cam = CameraPipeline(ONLY_EXPOSURE, PINHOLE, 64, 48, seed=0)
    out = cam.process(_flat(5), 0, (0, 0, 0), 0.0)  # 0.0015 linear would need 118× the reference exposure
    assert math.isclose(cam.exposure.shutter_s, 1 / 30) and math.isclose(cam.exposure.gain, 16.0)
    assert math.isclose(_linear(out).mean(), srgb_to_linear(np.array(5 / 255)) * (1 / 30 / 0.01) * 16, rel_tol=0.02)
    assert _linear(out).mean() < 0.1  # under-exposed: the gain is at its limit
    fast = replace(ONLY_EXPOSURE, shutter_min_s=0.05, shutter_max_s=0.1)
    cam = CameraPipeline(fast, PINHOLE, 64, 48, seed=0)
    out = cam.process(_flat(180), 0, (0, 0, 0), 0.0)  # the shortest shutter lets in 5× the reference light
    assert cam.exposure.value == 5.0 and out.min() == 255  # over-exposed: clipped white


def test_exposure_prefers_the_shutter_and_only_then_gains():
    e = CameraEffects()
    assert exposure_for(e, 2.0) == exposure_for(e, 2.0)
    x = exposure_for(e, 2.0)
    assert (x.shutter_s, x.gain) == (0.02, 1.0)
    x = exposure_for(e, 10.0)
    assert x.shutter_s == 1 / 30 and math.isclose(x.gain, 3.0)
    assert exposure_for(e, 1e-6).shutter_s == e.shutter_min_s


@pytest.mark.parametrize("level", [180, 20])  # a bright frame at gain 1; a dark one, amplified
def test_noise_variance_matches_the_model_at_the_frame_s_signal_and_gain(level):
    effects = CameraEffects(motion_blur=False, vignetting=0.0, jpeg_quality=0)
    cam = CameraPipeline(effects, PINHOLE, 200, 200, seed=3)
    out = cam.process(_flat(level, 200, 200), 0, (0, 0, 0), 0.0)
    signal = srgb_to_linear(np.array(level / 255)) * cam.exposure.value
    assert math.isclose(signal, 0.18, rel_tol=1e-5)  # settled at the target whatever the scene
    lin = _linear(out)
    code = linear_to_srgb(signal)
    step = srgb_to_linear(code + 0.5 / 255) - srgb_to_linear(code - 0.5 / 255)  # one 8-bit code in linear light
    expected = noise_variance(signal, cam.exposure.gain, effects) + step ** 2 / 12
    assert abs(lin.var() / expected - 1) < 0.05, (lin.var(), expected, cam.exposure)
    if level == 20:
        assert cam.exposure.gain > 6  # dark frames are noisier: the gain amplifies shot and read noise


def test_a_yaw_blur_smears_a_vertical_edge_by_f_omega_t_pixels():
    img = np.zeros((32, 200, 3), np.float32)
    img[:, 100:] = 1.0
    f, yaw, dt, shutter = 300.0, 0.3, 0.5, 0.02  # the shutter is open 4% of the step: 0.012 rad of turn
    blurred = motion_blur(img, (0.0, 0.0, yaw), dt, shutter, f, 3.0)
    shift = f * yaw * shutter / dt
    assert math.isclose(shift, 3.6)
    row = blurred[16, :, 0]
    # Averaging the image shifted by 0 … 3.6 px moves the edge by 1.8 px on average: exactly the area gained.
    assert math.isclose(row.sum() - img[16, :, 0].sum(), shift / 2, abs_tol=0.02)
    ramp = np.count_nonzero((row > 0.02) & (row < 0.98))
    assert shift - 1 <= ramp <= shift + 2, row[90:110]
    assert np.array_equal(blurred[:, :, 0], blurred[:, :, 1])  # one blur for all channels, no vertical smear
    assert np.allclose(blurred[0], blurred[31])


def test_forward_motion_blurs_radially_about_the_centre():
    img = np.zeros((121, 241, 3), np.float32)
    img[58:63, 198:203] = 1.0  # a small square 80 px right of the centre
    blurred = motion_blur(img, (1.5, 0.0, 0.0), 0.5, 0.05, 200.0, 3.0)  # 0.15 m of travel, 5% zoom at 3 m
    ys, xs = np.nonzero(blurred[..., 0] > 1e-3)
    assert xs.min() < 196 and xs.max() <= 203  # smeared towards the centre (the scene was smaller earlier)
    assert ys.min() >= 57 and ys.max() <= 63   # along the radius only
    w = blurred[..., 0]
    cx = (w * np.arange(241)).sum() / w.sum() - 120
    assert math.isclose(cx, 80 * np.mean(1 / (1 + 0.05 * np.linspace(0, 1, 5))), abs_tol=0.2)


@pytest.mark.parametrize("strength", [1.0, 0.5])
def test_vignetting_follows_cos4_of_the_ray_angle(strength):
    effects = CameraEffects(auto_exposure=False, motion_blur=False, noise=False, vignetting=strength, jpeg_quality=0)
    cam = CameraPipeline(effects, PINHOLE, 64, 48, seed=0)
    out = cam.process(_flat(200), 0, (0, 0, 0), 0.0).astype(int)
    theta = ray_angles(PINHOLE, 64, 48)
    expected = srgb_to_linear(np.array(200 / 255)) * (1 - strength * (1 - np.cos(theta) ** 4))
    assert np.abs(out[..., 0] - np.rint(255 * linear_to_srgb(expected))).max() <= 1  # within the 12-bit rounding
    assert out[0, 0, 0] < out[24, 32, 0] - 20


def test_the_fisheye_meters_inside_its_circle_and_stays_black_outside():
    lens = Lens("fisheye", 180)
    cam = CameraPipeline(CameraEffects(vignetting=0.0, noise=False, jpeg_quality=0), lens, 96, 64, seed=0)
    img = (_flat(60, 96, 64) * (coverage(lens, 96, 64) > 0)[..., None]).astype(np.uint8)
    out = cam.process(img, 0, (0.5, 0, 0.1), 0.83)
    inside, outside = coverage(lens, 96, 64) == 1, coverage(lens, 96, 64) == 0
    assert abs(_linear(out)[inside].mean() - 0.18) < 0.01
    assert out[outside].max() == 0


def test_jpeg_is_opencv_s_encode_and_decode_of_the_camera_image():
    img = cv2.resize(cv2.imread(str(CORRIDOR / "0000030.jpg"))[:, :, ::-1], (64, 48))
    raw = CameraPipeline(CameraEffects(jpeg_quality=0), PINHOLE, 64, 48, seed=9).process(img, 4, (0.5, 0, 0.1), 0.8)
    jpg = CameraPipeline(CameraEffects(jpeg_quality=80), PINHOLE, 64, 48, seed=9).process(img, 4, (0.5, 0, 0.1), 0.8)
    ok, data = cv2.imencode(".jpg", raw[:, :, ::-1], [cv2.IMWRITE_JPEG_QUALITY, 80])
    assert np.array_equal(jpg, cv2.imdecode(data, cv2.IMREAD_COLOR)[:, :, ::-1])
    assert not np.array_equal(jpg, raw)


def test_same_seed_same_bytes_another_seed_or_frame_other_bytes():
    img = cv2.resize(cv2.imread(str(CORRIDOR / "0000060.jpg"))[:, :, ::-1], (80, 60))

    def run(seed):
        cam = CameraPipeline(CameraEffects(), Lens(), 80, 60, seed)
        return [cam.process(img, k, (0.5, 0.0, 0.05 * k), 0.83 if k else 0.0) for k in range(3)]

    a, b, c = run(5), run(5), run(6)
    assert all(np.array_equal(x, y) for x, y in zip(a, b))
    assert not any(np.array_equal(x, y) for x, y in zip(a, c))
    settled = CameraPipeline(CameraEffects(motion_blur=False), Lens(), 80, 60, 5)
    first, second = (settled.process(img, k, (0, 0, 0), 0.83) for k in (1, 2))
    assert not np.array_equal(first, second)  # each frame draws its own noise


def test_with_every_effect_off_the_image_comes_back_unchanged():
    img = np.stack(np.meshgrid(np.arange(256), np.arange(3)), -1)[..., :1].repeat(3, -1).astype(np.uint8)
    img = np.ascontiguousarray(img.transpose(1, 0, 2)[:, :3].reshape(256, 3, 3))
    cam = CameraPipeline(CameraEffects.off(), Lens("pinhole", 60), 3, 256, seed=0)
    assert np.array_equal(cam.process(img, 0, (1, 0, 1), 0.5), img)  # all 256 levels through the 12-bit path


def test_describe_records_the_lens_every_effect_and_the_seed():
    effects = CameraEffects(jpeg_quality=90)
    d = CameraPipeline(effects, Lens("fisheye", 185, circle=1.1), 320, 240, seed=11).describe()
    assert json.loads(json.dumps(d)) == d
    assert d["seed"] == 11 and CameraEffects(**d["effects"]) == effects
    assert d["stages"] == ["auto-exposure", "motion blur", "vignetting", "noise", "12-bit ADC", "sRGB", "JPEG"]
    off = CameraPipeline(CameraEffects.off(), Lens(), 32, 24, seed=0).describe()
    assert off["stages"] == ["12-bit ADC", "sRGB"]
    assert d["lens"]["model"] == "fisheye" and d["lens"]["circle"] == 1.1 and d["lens"]["cx"] == 159.5


def test_recipe_sections_are_validated_field_by_field():
    import yaml

    for text in ("effects: none", "effects: off", "effects: false", "effects:"):  # YAML reads `off` as false
        assert camera_effects_from_dict(yaml.safe_load(text)["effects"], "s.yaml") == CameraEffects.off()
    e = camera_effects_from_dict({"jpeg_quality": 95, "noise": False, "vignetting": 0.2}, "s.yaml")
    assert (e.jpeg_quality, e.noise, e.vignetting, e.gain_max) == (95, False, 0.2, 16.0)
    bad = [({"jpeg": 80}, "field 'jpeg': unknown field"), ({"noise": "yes"}, "field 'noise': expected true or false"),
           ({"vignetting": 2}, "field 'vignetting': must be at most 1.0"),
           ({"shutter_min_s": 0.5, "shutter_max_s": 0.1}, "shutter_min_s 0.5 exceeds")]
    for data, message in bad:
        with pytest.raises(InputError, match=message) as err:
            camera_effects_from_dict(data, "s.yaml")
        assert str(err.value).startswith("s.yaml: camera: effects") and "\n" not in str(err.value)
    assert lens_from_dict({"kind": "fisheye", "fov_deg": 190, "circle": 1.2}, "s.yaml") == Lens("fisheye", 190, circle=1.2)
    assert lens_from_dict({}, "s.yaml") == Lens()
    for data, message in [({"kind": "fisheye", "k1": 0.1}, "field 'k1': applies to the radial lens only"),
                          ({"kind": "radial", "fov_deg": 120, "k1": -0.5, "k2": 0.0}, "field 'k1': .*fold"),
                          ({"fov_deg": 170}, "field 'fov_deg': must be at most 150"),
                          ({"kind": "cylindrical"}, "field 'kind': unknown value")]:
        with pytest.raises(InputError, match=message):
            lens_from_dict(data, "s.yaml")
