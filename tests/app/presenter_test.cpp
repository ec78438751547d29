// The presenter and its controller: keyboard toggles, dragging the disk point (thesis 4.3.3),
// the face synthesised there, and the avatar following it (the controller's commands applied by
// the main thread's stages, app/main_thread.h). Events are injected as a window would deliver
// them; what is checked is the composed image and the avatar's weights.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>

#include "app/main_thread.h"
#include "app/presenter.h"
#include "app/view_controller.h"
#include "avatar/model/default_head.h"
#include "synthetic_person.h"

namespace mimic::app {
namespace {

using render::InputEvent;

InputEvent key(char c) { return {InputEvent::Kind::kChar, static_cast<char32_t>(c), {}}; }
InputEvent mouse(InputEvent::Kind kind, cv::Point2f p) { return {kind, 0, p}; }

TEST(ViewController, TogglesAndDragging) {
  const cv::Rect disk(8, 472, 240, 240);
  ViewController c(disk, /*controllable=*/true);
  EXPECT_TRUE(c.toggles().camera);
  c.handle(key('c'));
  c.handle(key('?'));
  c.handle(key('t'));
  EXPECT_FALSE(c.toggles().camera);
  EXPECT_TRUE(c.toggles().help);
  EXPECT_FALSE(c.trackerEnabled());
  // A press outside the disk does nothing; inside it grabs the point.
  c.handle(mouse(InputEvent::Kind::kMousePress, {600, 100}));
  EXPECT_FALSE(c.dragging());
  EXPECT_EQ(c.mode(), ControlMode::kImitate);
  const render::DiskGeometry g = render::diskGeometry(disk.size());
  const cv::Point2f at = g.toPixel({0.5f, 0.25f}) + cv::Point2f(disk.tl());
  c.handle(mouse(InputEvent::Kind::kMousePress, at));
  EXPECT_TRUE(c.dragging());
  EXPECT_EQ(c.mode(), ControlMode::kControl);
  EXPECT_NEAR(c.controlPoint().x, 0.5f, 1e-4);
  EXPECT_NEAR(c.controlPoint().y, 0.25f, 1e-4);
  // Dragging far outside clamps onto the rim, in the same direction.
  c.handle(mouse(InputEvent::Kind::kMouseMove, g.toPixel({3.0f, 0.0f}) + cv::Point2f(disk.tl())));
  EXPECT_NEAR(c.controlPoint().x, 1.0f, 1e-4);
  EXPECT_NEAR(c.controlPoint().y, 0.0f, 1e-4);
  c.handle(mouse(InputEvent::Kind::kMouseRelease, {0, 0}));
  EXPECT_FALSE(c.dragging());
  EXPECT_EQ(c.mode(), ControlMode::kControl) << "the point stays where it was dropped";
  c.handle(mouse(InputEvent::Kind::kMouseMove, at));
  EXPECT_NEAR(c.controlPoint().x, 1.0f, 1e-4) << "moves without the button change nothing";
  c.handle(key('i'));
  EXPECT_EQ(c.mode(), ControlMode::kImitate);
}

TEST(ViewController, NoDraggingWithoutAPersonModelAndHelpListsEveryShortcut) {
  ViewController c({0, 0, 200, 200}, /*controllable=*/false);
  c.handle(mouse(InputEvent::Kind::kMousePress, {100, 100}));
  EXPECT_FALSE(c.dragging());
  EXPECT_EQ(c.mode(), ControlMode::kImitate);
  for (const Shortcut& s : ViewController::shortcuts()) {
    bool listed = false;
    for (const std::string& line : ViewController::helpLines()) listed |= line[0] == s.key;
    EXPECT_TRUE(listed) << s.key;
  }
}

class PresenterTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    auto reader = analysis::ExpressionReader::create(
        std::make_shared<const analysis::PersonModel>(testing::syntheticPersonModel()));
    ASSERT_TRUE(reader) << reader.error().message;
    reader_ = new analysis::ExpressionReader(std::move(*reader));
  }
  static void TearDownTestSuite() { delete reader_; }

  void SetUp() override {
    MainThreadOptions options;
    options.view.viewSize = {960, 540};
    options.draw = true;
    options.avatar = true;
    options.spec.dynamicsPath = std::string(MIMIC_SOURCE_DIR) + "/config/dynamics_default.json";
    main_ = std::make_unique<MainThread>(options, reader_, nullptr, trackerEnabled_);
    auto opened = main_->open();
    ASSERT_TRUE(opened) << opened.error().message;
    presenter_ = main_->presenter();
    ASSERT_NE(presenter_, nullptr);
    face_.status = analysis::FitStatus::kOk;
    const analysis::Shape68 n = analysis::syntheticFrontalFace();
    for (int i = 0; i < 68; ++i)
      face_.landmarksPx[i] = analysis::toVector2d(cv::Point2f(320, 240) + 4.0f * analysis::toPoint2f(n[i]));
  }

  void present(int frames = 1) {
    for (int i = 0; i < frames; ++i) {
      timestampUs_ += 40000;
      auto frame = std::make_shared<capture::Frame>();
      frame->bgr = cv::Mat(480, 640, CV_8UC3, cv::Scalar(90, 110, 130));
      frame->timestampUs = timestampUs_;
      AnalysedFrame item;
      item.frame = std::move(frame);
      item.face = face_;
      int64_t displayedUs = 0, latencyUs = 0;
      auto shown = main_->frame(item, 25, displayedUs, latencyUs);
      ASSERT_TRUE(shown) << shown.error().message;
    }
  }
  std::vector<float> weights() const {
    const avatar::AvatarPose* pose = main_->lastPose();
    return pose ? pose->weights : std::vector<float>{};
  }
  float weight(const char* name) const {
    // The main thread drives the generated default head (no --avatar).
    static const avatar::AvatarModel model = avatar::toAvatarModel(avatar::buildDefaultHead());
    return weights().at(static_cast<size_t>(*model.findChannel(name)));
  }
  cv::Point2f diskPixel(cv::Point2f p) const {
    const cv::Rect r = presenter_->composer().manifoldRect();
    return render::diskGeometry(r.size()).toPixel(p) + cv::Point2f(r.tl());
  }

  static analysis::ExpressionReader* reader_;
  std::atomic<bool> trackerEnabled_{true};
  std::unique_ptr<MainThread> main_;
  Presenter* presenter_ = nullptr;
  int64_t timestampUs_ = 0;
  analysis::FaceFit face_;
};
analysis::ExpressionReader* PresenterTest::reader_ = nullptr;

TEST_F(PresenterTest, DraggingShowsThePersonsFaceSynthesisedAtThePoint) {
  present();
  const cv::Rect inset = presenter_->composer().faceInsetRect();
  const cv::Mat before = presenter_->lastView()(inset).clone();
  const float a = reader_->directionAngles()[0];
  const cv::Point2f target(0.8f * std::cos(a), 0.8f * std::sin(a));
  presenter_->inject(mouse(InputEvent::Kind::kMousePress, diskPixel(target)));
  present();
  EXPECT_NEAR(presenter_->controller().controlPoint().x, target.x, 0.01);
  EXPECT_NEAR(presenter_->controller().controlPoint().y, target.y, 0.01);
  // The inset is exactly the AAM face at the point (inside its 1-px frame).
  cv::Mat expected;
  cv::cvtColor(reader_->synthesizeAt(presenter_->controller().controlPoint(), inset.size()), expected,
               cv::COLOR_GRAY2BGR);
  const cv::Rect inner(1, 1, inset.width - 2, inset.height - 2);
  EXPECT_EQ(cv::norm(presenter_->lastView()(inset)(inner), expected(inner), cv::NORM_INF), 0);
  EXPECT_GT(cv::norm(before(inner), expected(inner), cv::NORM_INF), 0) << "no inset before";
  // Dragging elsewhere changes the face.
  const float b = reader_->directionAngles()[1];
  presenter_->inject(mouse(InputEvent::Kind::kMouseMove, diskPixel({0.9f * std::cos(b), 0.9f * std::sin(b)})));
  present();
  EXPECT_GT(cv::norm(presenter_->lastView()(inset)(inner), expected(inner), cv::NORM_INF), 40);
}

TEST_F(PresenterTest, TheAvatarFollowsTheDraggedPointTowardsJoy) {
  const auto& labels = reader_->model().labels;
  const auto joy = std::find(labels.begin(), labels.end(), "joy");
  ASSERT_NE(joy, labels.end()) << "the synthetic model plants a joy direction";
  presenter_->inject(key('a'));  // no avatar drawing needed: the weights are what is checked
  present(25);  // imitating the neutral face
  const float neutralSmile = weight("mouthSmileLeft") + weight("mouthSmileRight");
  const float a = reader_->directionAngles()[joy - labels.begin()];
  presenter_->inject(mouse(InputEvent::Kind::kMousePress, diskPixel({std::cos(a), std::sin(a)})));
  presenter_->inject(mouse(InputEvent::Kind::kMouseRelease, {0, 0}));
  present(50);  // 2 s: the motion models settle
  const float joySmile = weight("mouthSmileLeft") + weight("mouthSmileRight");
  EXPECT_LT(neutralSmile, 0.1);
  EXPECT_GT(joySmile, neutralSmile + 0.2);
  // Back to imitating the (neutral) tracked face: the smile relaxes.
  presenter_->inject(key('i'));
  present(50);
  EXPECT_LT(weight("mouthSmileLeft") + weight("mouthSmileRight"), 0.1);
}

TEST_F(PresenterTest, ShortcutsHidePanelsAndShowTheHelp) {
  present();
  const cv::Mat shown = presenter_->lastView().clone();
  presenter_->inject(key('a'));
  presenter_->inject(key('?'));
  present();
  const cv::Mat& v = presenter_->lastView();
  const cv::Rect avatar = presenter_->composer().avatarRect();
  // Hidden avatar: its panel is the plain panel colour (18,16,15) away from the hint text
  // and the help box.
  EXPECT_EQ(v.at<cv::Vec3b>(avatar.y + avatar.height - 5, avatar.x + avatar.width - 5),
            cv::Vec3b(18, 16, 15));
  // Help box: the centre of the view is darkened and carries text, so it differs.
  const cv::Rect centre(v.cols / 2 - 100, v.rows / 2 - 60, 200, 120);
  EXPECT_GT(cv::norm(v(centre), shown(centre), cv::NORM_L1) / centre.area(), 5.0);
}

TEST_F(PresenterTest, RefreshMovesTheAvatarBetweenAnalysisResults) {
  // A joyful target (the dragged point), then no new analysis result: refresh() at display rate
  // keeps stepping the motion models and redraws the avatar panel each time.
  const auto& labels = reader_->model().labels;
  const auto joy = std::find(labels.begin(), labels.end(), "joy");
  ASSERT_NE(joy, labels.end());
  const float a = reader_->directionAngles()[joy - labels.begin()];
  presenter_->inject(mouse(InputEvent::Kind::kMousePress, diskPixel({std::cos(a), std::sin(a)})));
  presenter_->inject(mouse(InputEvent::Kind::kMouseRelease, {0, 0}));
  present();
  const cv::Rect panel = presenter_->composer().avatarRect();
  const cv::Rect below(panel.x + 1, panel.y + render::ViewComposer::kHudHeight, panel.width - 1,
                       panel.height - render::ViewComposer::kHudHeight);
  const cv::Mat hud = presenter_->lastView()(cv::Rect(0, 0, panel.x + panel.width, 20)).clone();
  int64_t now = timestampUs_;
  std::vector<float> smiles;
  cv::Mat previous = presenter_->lastView()(below).clone();
  int redrawn = 0;
  for (int i = 0; i < 30; ++i) {  // 30 display steps of 1/60 s after one analysed frame
    now += 16667;
    ASSERT_TRUE(main_->idle(now));
    smiles.push_back(weight("mouthSmileLeft") + weight("mouthSmileRight"));
    if (i >= 10) redrawn += cv::norm(presenter_->lastView()(below), previous, cv::NORM_INF) > 0;
    previous = presenter_->lastView()(below).clone();
  }
  EXPECT_GT(smiles.back(), smiles.front() + 0.1) << "the smile grows without new frames";
  EXPECT_GE(redrawn, 17) << "of 20 refreshes, the avatar panel changed";
  // Only the avatar's pixels change: the HUD strip stays as composed.
  EXPECT_EQ(cv::norm(presenter_->lastView()(cv::Rect(0, 0, panel.x + panel.width, 20)), hud,
                     cv::NORM_INF), 0);
  // A refresh at or before the last step changes nothing.
  const std::vector<float> w = weights();
  ASSERT_TRUE(main_->idle(now));
  EXPECT_EQ(weights(), w);
}

}  // namespace
}  // namespace mimic::app
