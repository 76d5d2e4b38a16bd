// seatwin::sensors: the sensor models live in laser/, mbes/ and nav/ (see sensors/README.md).
namespace seatwin::sensors {}
