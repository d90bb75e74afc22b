//! `ros2msg` schema texts of the messages objloc writes: each type's definition followed by
//! those of the types it uses, as rosbag2 stores them in an MCAP, so Foxglove and
//! `mcap-ros2-support` decode the messages without a ROS installation. Layouts are ROS 2
//! Humble's.

const SEP: &str =
    "================================================================================\n";

const HEADER: &str = "builtin_interfaces/Time stamp\nstring frame_id\n";
const TIME: &str = "int32 sec\nuint32 nanosec\n";
const POSE: &str = "Point position\nQuaternion orientation\n";
const POINT: &str = "float64 x\nfloat64 y\nfloat64 z\n";
const QUATERNION: &str = "float64 x 0\nfloat64 y 0\nfloat64 z 0\nfloat64 w 1\n";
const VECTOR3: &str = "float64 x\nfloat64 y\nfloat64 z\n";

fn with_deps(main: &str, deps: &[(&str, &str)]) -> String {
    let mut s = String::from(main);
    for (name, text) in deps {
        s.push_str(SEP);
        s.push_str("MSG: ");
        s.push_str(name);
        s.push('\n');
        s.push_str(text);
    }
    s
}

fn header_deps() -> [(&'static str, &'static str); 2] {
    [
        ("std_msgs/Header", HEADER),
        ("builtin_interfaces/Time", TIME),
    ]
}

fn pose_deps() -> [(&'static str, &'static str); 3] {
    [
        ("geometry_msgs/Pose", POSE),
        ("geometry_msgs/Point", POINT),
        ("geometry_msgs/Quaternion", QUATERNION),
    ]
}

/// `geometry_msgs/msg/PoseWithCovarianceStamped`.
#[must_use]
pub fn pose_with_covariance_stamped() -> String {
    let mut deps = header_deps().to_vec();
    deps.push((
        "geometry_msgs/PoseWithCovariance",
        "Pose pose\nfloat64[36] covariance\n",
    ));
    deps.extend(pose_deps());
    with_deps(
        "std_msgs/Header header\ngeometry_msgs/PoseWithCovariance pose\n",
        &deps,
    )
}

/// `geometry_msgs/msg/PoseArray`.
#[must_use]
pub fn pose_array() -> String {
    let mut deps = header_deps().to_vec();
    deps.extend(pose_deps());
    with_deps(
        "std_msgs/Header header\ngeometry_msgs/Pose[] poses\n",
        &deps,
    )
}

/// `visualization_msgs/msg/MarkerArray` (Humble's `Marker`).
#[must_use]
pub fn marker_array() -> String {
    let marker = "int32 ARROW=0\nint32 CUBE=1\nint32 SPHERE=2\nint32 CYLINDER=3\nint32 LINE_STRIP=4\nint32 LINE_LIST=5\nint32 CUBE_LIST=6\nint32 SPHERE_LIST=7\nint32 POINTS=8\nint32 TEXT_VIEW_FACING=9\nint32 MESH_RESOURCE=10\nint32 TRIANGLE_LIST=11\nint32 ADD=0\nint32 MODIFY=0\nint32 DELETE=2\nint32 DELETEALL=3\n\
std_msgs/Header header\nstring ns\nint32 id\nint32 type\nint32 action\ngeometry_msgs/Pose pose\ngeometry_msgs/Vector3 scale\nstd_msgs/ColorRGBA color\nbuiltin_interfaces/Duration lifetime\nbool frame_locked\ngeometry_msgs/Point[] points\nstd_msgs/ColorRGBA[] colors\nstring text\nstring mesh_resource\nbool mesh_use_embedded_materials\n";
    let mut deps = vec![("visualization_msgs/Marker", marker)];
    deps.extend(header_deps());
    deps.extend(pose_deps());
    deps.push(("geometry_msgs/Vector3", VECTOR3));
    deps.push((
        "std_msgs/ColorRGBA",
        "float32 r\nfloat32 g\nfloat32 b\nfloat32 a\n",
    ));
    deps.push(("builtin_interfaces/Duration", TIME));
    with_deps("visualization_msgs/Marker[] markers\n", &deps)
}

/// `nav_msgs/msg/OccupancyGrid`.
#[must_use]
pub fn occupancy_grid() -> String {
    let mut deps = header_deps().to_vec();
    deps.push((
        "nav_msgs/MapMetaData",
        "builtin_interfaces/Time map_load_time\nfloat32 resolution\nuint32 width\nuint32 height\ngeometry_msgs/Pose origin\n",
    ));
    deps.extend(pose_deps());
    with_deps(
        "std_msgs/Header header\nnav_msgs/MapMetaData info\nint8[] data\n",
        &deps,
    )
}

/// `tf2_msgs/msg/TFMessage`.
#[must_use]
pub fn tf_message() -> String {
    let mut deps = vec![(
        "geometry_msgs/TransformStamped",
        "std_msgs/Header header\nstring child_frame_id\nTransform transform\n",
    )];
    deps.extend(header_deps());
    deps.push((
        "geometry_msgs/Transform",
        "Vector3 translation\nQuaternion rotation\n",
    ));
    deps.push(("geometry_msgs/Vector3", VECTOR3));
    deps.push(("geometry_msgs/Quaternion", QUATERNION));
    with_deps("geometry_msgs/TransformStamped[] transforms\n", &deps)
}

/// `nav_msgs/msg/Odometry`.
#[must_use]
pub fn odometry() -> String {
    let mut deps = header_deps().to_vec();
    deps.push((
        "geometry_msgs/PoseWithCovariance",
        "Pose pose\nfloat64[36] covariance\n",
    ));
    deps.extend(pose_deps());
    deps.push((
        "geometry_msgs/TwistWithCovariance",
        "Twist twist\nfloat64[36] covariance\n",
    ));
    deps.push(("geometry_msgs/Twist", "Vector3 linear\nVector3 angular\n"));
    deps.push(("geometry_msgs/Vector3", VECTOR3));
    with_deps(
        "std_msgs/Header header\nstring child_frame_id\ngeometry_msgs/PoseWithCovariance pose\ngeometry_msgs/TwistWithCovariance twist\n",
        &deps,
    )
}

/// `sensor_msgs/msg/LaserScan`.
#[must_use]
pub fn laser_scan() -> String {
    with_deps(
        "std_msgs/Header header\nfloat32 angle_min\nfloat32 angle_max\nfloat32 angle_increment\nfloat32 time_increment\nfloat32 scan_time\nfloat32 range_min\nfloat32 range_max\nfloat32[] ranges\nfloat32[] intensities\n",
        &header_deps(),
    )
}
