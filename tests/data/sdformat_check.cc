#include <iostream>
#include <sdf/sdf.hh>
int main(int argc, char **argv) {
  sdf::Root root;
  sdf::Errors errors = root.Load(argv[1]);
  for (const auto &e : errors) std::cout << "error " << e.Message() << "\n";
  const sdf::Model *model = root.Model();
  if (!model) { std::cout << "error no model\n"; return 2; }
  std::cout << "model " << model->Name() << "\n";
  const sdf::Link *link = model->LinkByIndex(0);
  std::cout << "link " << link->Name() << "\n";
  auto in = link->Inertial();
  std::cout << "mass " << in.MassMatrix().Mass() << "\n";
  std::cout << "com " << in.Pose().Pos().X() << " " << in.Pose().Pos().Y() << " " << in.Pose().Pos().Z() << "\n";
  auto moi = in.Moi();
  std::cout << "ixx " << moi(0,0) << "\nixy " << moi(0,1) << "\nizz " << moi(2,2) << "\n";
  const sdf::Collision *c = link->CollisionByIndex(0);
  std::cout << "collision_z " << c->RawPose().Pos().Z() << "\n";
  std::cout << "radius " << c->Geom()->SphereShape()->Radius() << "\n";
  sdf::ElementPtr p = model->Element()->GetElement("plugin");
  std::cout << "plugin " << p->Get<std::string>("filename") << " " << p->Get<std::string>("name") << "\n";
  for (sdf::ElementPtr e = p->GetFirstElement(); e; e = e->GetNextElement())
    std::cout << "term " << e->GetName() << " " << e->GetValue()->GetAsString() << "\n";
  return errors.empty() ? 0 : 1;
}
