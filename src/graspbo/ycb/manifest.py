"""What ``graspbo ycb fetch`` downloads: pinned sources, files, their sha256 and licences.

Every file is taken from a public repository at a pinned commit; its sha256 is that of the bytes
stored in the YCB directory, which has the layout the object catalogue reads
(:mod:`graspbo.sim.objects`): one folder per object, the elpis-lab URDFs next to their
``0xx_name/google_16k/`` sub-folder. Two stored files differ from their upstream blob and are
derived from it by the listed ``patches`` (regular-expression substitutions), the same edits
the reference copy of the set was made with: the chips can's ``model_vhacd_visual.urdf`` (the
upstream ``model.urdf`` with its missing visual mesh replaced by the collision mesh, which
PyBullet needs to load it) and the upright drill's ``textured_simple_reoriented.mtl`` (without
the ``map_Kd`` line of a texture the source does not hold).

The manifest covers the files whose hashes could be checked against a reference copy: the
paper's five objects and the lying power drill.
"""

from __future__ import annotations

from dataclasses import dataclass

#: Where the sources are served from; a mirror replaces this prefix (same paths below it).
DEFAULT_BASE_URL = "https://raw.githubusercontent.com"

#: The YCB papers the mesh data asks users to cite.
CITATION = (
    "B. Calli, A. Walsman, A. Singh, S. Srinivasa, P. Abbeel, A. M. Dollar, \"Benchmarking in "
    "Manipulation Research: Using the Yale-CMU-Berkeley Object and Model Set\", IEEE Robotics & "
    "Automation Magazine 22(3), 2015; B. Calli et al., \"The YCB object and Model set: Towards "
    "common benchmarks for manipulation research\", ICAR 2015"
)
#: Licence of the meshes themselves, as stated by the YCB project (ycbbenchmarks.com).
DATA_LICENCE = "YCB Object and Model Set (Calli et al., 2015; ycbbenchmarks.com), CC BY 4.0"


@dataclass(frozen=True)
class YcbFile:
    """One stored file.

    Parameters
    ----------
    path : str
        Path inside the YCB directory (``/``-separated).
    upstream : str
        Path of the blob in the source repository at its pinned commit.
    sha256 : str
        Hex sha256 of the stored bytes (after ``patches``).
    size : int
        Size of the stored bytes.
    patches : tuple of (bytes, bytes)
        ``re.sub`` pattern and replacement applied to the downloaded bytes, in order.
    """

    path: str
    upstream: str
    sha256: str
    size: int
    patches: tuple[tuple[bytes, bytes], ...] = ()


@dataclass(frozen=True)
class Source:
    """A public repository at a pinned commit.

    Parameters
    ----------
    repo : str
        ``owner/name`` on GitHub.
    commit : str
        The pinned commit.
    licence : str
        Licence of the repository's files.
    notices : tuple of YcbFile
        The repository's licence and README, stored under ``_licenses/`` for attribution.
    """

    repo: str
    commit: str
    licence: str
    notices: tuple[YcbFile, ...]

    def url(self, file: YcbFile, base_url: str = DEFAULT_BASE_URL) -> str:
        """The download URL of ``file`` below ``base_url``."""
        return f"{base_url.rstrip('/')}/{self.repo}/{self.commit}/{file.upstream}"


@dataclass(frozen=True)
class YcbObject:
    """A YCB object: its catalogue name and the files it needs.

    Parameters
    ----------
    name : str
        Name on the command line (the object catalogue's name).
    ycb_id : str
        YCB object id.
    title : str
        What the object is.
    source : Source
        Where its files come from.
    files : tuple of YcbFile
        Its files; URDFs are written last, so a URDF present means its meshes are.
    paper : bool
        One of the paper's five objects (fetched when no object is named).
    """

    name: str
    ycb_id: str
    title: str
    source: Source
    files: tuple[YcbFile, ...]
    paper: bool = True

    @property
    def folder(self) -> str:
        """The object's folder inside the YCB directory."""
        return self.files[0].path.split("/")[0]

    @property
    def size(self) -> int:
        """Bytes stored for the object (licence notices not included)."""
        return sum(file.size for file in self.files)


_ELPIS = Source(
    "elpis-lab/ycb_dataset", "de71485f9d582d8d59fd8721442260ead15729b4",
    "MIT (Copyright 2024 Elpis Lab)",
    (YcbFile("_licenses/elpis-lab_ycb_dataset_LICENSE", "LICENSE",
             "6a49de5b2d9e0585cb1e2833b5bb3c02525b08018448f8cd3820b4a12c6f9417", 1066),
     YcbFile("_licenses/elpis-lab_ycb_dataset_README.md", "README.md",
             "a0404c5f84411c3e5cc24690075f6a5d75b56930e0b0cb5e8e5e09c3b9e60b3b", 1721)),
)
_ELERAMP = Source(
    "eleramp/pybullet-object-models", "57cc4007607f6bcbb0a5364ccab7636faf7a91e4", "LGPL-2.1",
    (YcbFile("_licenses/eleramp_pybullet-object-models_LICENSE", "LICENSE",
             "998181d9fb5e524552392ab41f84bfbd2e004c4182babb1dc92ee72942b8a080", 26523),
     YcbFile("_licenses/eleramp_pybullet-object-models_README.md", "README.md",
             "4215ee1d4e1f613d1c059ce41c6926df9f952654762eca1fb4856e5b29967b3b", 5090)),
)


def _google_16k(folder: str, urdf: str, ycb_folder: str,
                hashes: tuple[tuple[str, int], ...]) -> tuple[YcbFile, ...]:
    """The five files of an elpis-lab object: its google_16k meshes, then its URDF."""
    names = ("textured.obj", "textured.mtl", "texture_map.jpg", "textured_vhacd.stl")
    meshes = tuple(
        YcbFile(f"{folder}/{ycb_folder}/google_16k/{name}", f"ycb/{ycb_folder}/google_16k/{name}",
                sha256, size)
        for name, (sha256, size) in zip(names, hashes[1:], strict=True)
    )
    return (*meshes, YcbFile(f"{folder}/{urdf}", f"ycb/{urdf}", *hashes[0]))


_MTL_16K = ("2b3f88cf763af3b0ad0cd77ff39a8609ce164de00129adc489b22e647d8d5ade", 66)
_CHIPS = "pybullet_object_models/ycb_objects/YcbChipsCan"
_DRILL = "pybullet_object_models/ycb_objects/YcbPowerDrill"

#: Every object the manifest holds, by name.
OBJECTS: dict[str, YcbObject] = {obj.name: obj for obj in (
    YcbObject("chips_can", "001", "chips can (Pringles)", _ELERAMP, (
        YcbFile("chips_can/collision_vhacd.obj", f"{_CHIPS}/collision_vhacd.obj",
                "d3f08c7923b1152a9080e93749c11107d189869b45a9fde6013a14d608bafc91", 11675),
        YcbFile("chips_can/collision_vhacd.mtl", f"{_CHIPS}/collision_vhacd.mtl",
                "0053e722817174f3dcc1bfac240521ba917b4aacc43fdec5f4940d39b1a8c3d3", 223),
        YcbFile("chips_can/textured.mtl", f"{_CHIPS}/textured.mtl",
                "1d2d14f9bf6bd3312bcf98e76ba4d3e1f223dd4a2a11174bfff135c1868eab03", 253),
        YcbFile("chips_can/textured.png", f"{_CHIPS}/textured.png",
                "1deaae43ffa259caa2a50a01b7400857416347acd74ce2cb971d52101648eb4e", 2649493),
        YcbFile("chips_can/model.urdf", f"{_CHIPS}/model.urdf",
                "705a0aca86867852bcaa0990e155db8a417e0559084b700a8d19904f4f155958", 861),
        YcbFile("chips_can/model_vhacd_visual.urdf", f"{_CHIPS}/model.urdf",
                "ad15432cbad53c07b43e9d29b4643137f5c03b849f9ef17de669938dbef5d1b9", 867,
                ((rb'<robot name="model\.urdf">', b'<robot name="chips_can">'),
                 (rb'filename="textured\.obj"', b'filename="collision_vhacd.obj"'))),
    )),
    YcbObject("mustard_bottle", "006", "mustard bottle", _ELPIS, _google_16k(
        "mustard_bottle", "mustard_bottle.urdf", "006_mustard_bottle", (
            ("b54b73d0778cf90fb466db54b21bd86487864305813f2fe1052f36efc0285f1f", 762),
            ("aa81d47a5c37431c7c0b602e78982091af97219bff03ad5a63dc0f7e94153b19", 1435064),
            _MTL_16K,
            ("9ddd498a3b4fce4ffe5997609825a59f77aba9aa6ea7639c0ec8571ef1b05ba8", 752009),
            ("b5c6077dc3ff28f115124e68c8eabea5251d781141728be4edc24973132995b6", 55884)))),
    YcbObject("ycb_mug", "025", "mug", _ELPIS, _google_16k(
        "mug", "mug.urdf", "025_mug", (
            ("6c2bfddb909a9af42ae6fa6c405076b269baed674ef72d2e688899aac61ebc1b", 733),
            ("2d40b407e9e97402de788bebaa703ff03d682da95318db5ff9bfa1aa083b3a57", 1489543),
            _MTL_16K,
            ("b16c6e36893c78fc7ba5ff85bf42c665a21c8a50ab4d36b26b0ca6925e07a03b", 812982),
            ("cb21268c74d52541e8f507e153c237b85a436bbd5c9af1cefc3ea49516649f57", 71884)))),
    YcbObject("power_drill", "035", "power drill standing on its battery", _ELERAMP, (
        YcbFile("power_drill_upright/collision_vhacd.obj", f"{_DRILL}/collision_vhacd.obj",
                "a35a3dbb9729df91fcd760f68a6dcfd08284ac524cb8c1fb2069ca0da3624012", 31786),
        YcbFile("power_drill_upright/collision_vhacd.mtl", f"{_DRILL}/collision_vhacd.mtl",
                "ba8975fff618ff010193dbfd75dbb7b4212e2ea22088ae6c25bac9cc2a491191", 229),
        YcbFile("power_drill_upright/textured_simple_reoriented.obj",
                f"{_DRILL}/textured_simple_reoriented.obj",
                "a9e73486499d98c9fd15921254338ab9eccfc35ab40b8f1e04c4b151cce7690f", 1348482),
        YcbFile("power_drill_upright/textured_simple_reoriented.mtl",
                f"{_DRILL}/textured_simple_reoriented.mtl",
                "09f835227dddc592e679fc670cc37a8c4fe41b911b54d1f94c183a8da3c4fd04", 233,
                ((rb"(?m)^map_Kd[^\n]*\n", b""),)),
        YcbFile("power_drill_upright/model.urdf", f"{_DRILL}/model.urdf",
                "8380ad30c1a2c1abb50a1b0c8460f4ac41d27a4ca786b68d2e3560213c1719af", 823),
    )),
    YcbObject("lego_duplo", "073-a", "Lego Duplo brick (a)", _ELPIS, _google_16k(
        "lego_duplo", "a_lego_duplo.urdf", "073-a_lego_duplo", (
            ("5a9f5b95157ee3fc1ffe8e0f694f461df01f3ff74a28a2ca8f27e70196b0f4ea", 757),
            ("93182333ffe973d09573a1c7bd2b97fbaba75883837fd68aa02f622367f2bcb7", 1449963),
            _MTL_16K,
            ("641c226c8462b2132796ce1939cdcf532ea7c34dcb7a36eb5d432cbd0e7d26dd", 544032),
            ("971d374f950888280d69fb8ad724dd2d16dceff6e30a30a462fd229234f286f7", 56984)))),
    YcbObject("power_drill_lying", "035", "power drill lying on its side", _ELPIS, _google_16k(
        "power_drill", "power_drill.urdf", "035_power_drill", (
            ("afdc4878d85fc64b42ba4eb41ba1401406d62cd658f204f833b4fb2e72d296b2", 757),
            ("35d0cc4e55366c363f1fe9da2339895ee1e513f053e1525126db00538b729732", 1448208),
            _MTL_16K,
            ("476dc392aff9b24fb9f9f8fa8ea0a8d5da4a1cae8ba4a1876ee4c7fe72150e89", 670603),
            ("e87c0df55382bd4bee7a524a901277276714ac73ac7e64d98eada3e53e9d1038", 60384))),
              paper=False),
)}
