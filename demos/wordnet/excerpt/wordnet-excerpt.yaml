# Converted from WordNet 3.0 (data.noun) by demos/wordnet/convert.py; WordNet's license: LICENSE.
semnet: 1
name: wordnet_excerpt
defaults: {energy: 4}
nodes:
  n00001740: {label: entity}
  n00001930: {label: physical entity}
  n00002684: {label: object}
  n00003553: {label: whole}
  n00004258: {label: living thing}
  n00004475: {label: organism}
  n00015388: {label: animal}
  n00021939: {label: artifact}
  n00027167: {label: location}
  n01317541: {label: domestic animal}
  n01322604: {label: puppy}
  n01466257: {label: chordate}
  n01471682: {label: vertebrate}
  n01861778: {label: mammal}
  n01886756: {label: placental}
  n02075296: {label: carnivore}
  n02083346: {label: canine}
  n02084071: {label: dog}
  n02084732: {label: pooch}
  n02084861: {label: cur}
  n02085019: {label: feist}
  n02085118: {label: pariah dog}
  n02085272: {label: lapdog}
  n02085374: {label: toy dog}
  n02085620: {label: Chihuahua}
  n02085782: {label: Japanese spaniel}
  n02085936: {label: Maltese dog}
  n02086079: {label: Pekinese}
  n02086240: {label: Shih Tzu}
  n02086346: {label: toy spaniel}
  n02086478: {label: English toy spaniel}
  n02086646: {label: Blenheim spaniel}
  n02086753: {label: King Charles spaniel}
  n02086910: {label: papillon}
  n02087046: {label: toy terrier}
  n02087122: {label: hunting dog}
  n02087314: {label: courser}
  n02087394: {label: Rhodesian ridgeback}
  n02087551: {label: hound}
  n02088094: {label: Afghan hound}
  n02088238: {label: basset}
  n02088364: {label: beagle}
  n02088466: {label: bloodhound}
  n02088632: {label: bluetick}
  n02088745: {label: boarhound}
  n02088839: {label: coonhound}
  n02088992: {label: coondog}
  n02089078: {label: black and tan coonhound}
  n02089232: {label: dachshund}
  n02089468: {label: sausage dog}
  n02089555: {label: foxhound}
  n02089725: {label: American foxhound}
  n02089867: {label: Walker hound}
  n02089973: {label: English foxhound}
  n02090129: {label: harrier}
  n02090253: {label: Plott hound}
  n02090379: {label: redbone}
  n02090475: {label: wolfhound}
  n02090622: {label: borzoi}
  n02090721: {label: Irish wolfhound}
  n02090827: {label: greyhound}
  n02091032: {label: Italian greyhound}
  n02091134: {label: whippet}
  n02091244: {label: Ibizan hound}
  n02091467: {label: Norwegian elkhound}
  n02091635: {label: otterhound}
  n02091831: {label: Saluki}
  n02092002: {label: Scottish deerhound}
  n02092173: {label: staghound}
  n02092339: {label: Weimaraner}
  n02092468: {label: terrier}
  n02093056: {label: bullterrier}
  n02093256: {label: Staffordshire bullterrier}
  n02093428: {label: American Staffordshire terrier}
  n02093647: {label: Bedlington terrier}
  n02093754: {label: Border terrier}
  n02093859: {label: Kerry blue terrier}
  n02093991: {label: Irish terrier}
  n02094114: {label: Norfolk terrier}
  n02094258: {label: Norwich terrier}
  n02094433: {label: Yorkshire terrier}
  n02094562: {label: rat terrier}
  n02095050: {label: fox terrier}
  n02095412: {label: wirehair}
  n02096051: {label: Airedale}
  n02096177: {label: cairn}
  n02096294: {label: Australian terrier}
  n02096437: {label: Dandie Dinmont}
  n02096585: {label: Boston bull}
  n02096756: {label: schnauzer}
  n02097298: {label: Scotch terrier}
  n02097474: {label: Tibetan terrier}
  n02097658: {label: silky terrier}
  n02097786: {label: Skye terrier}
  n02098105: {label: soft coated wheaten terrier}
  n02098286: {label: West Highland white terrier}
  n02098413: {label: Lhasa}
  n02098550: {label: sporting dog}
  n02098806: {label: bird dog}
  n02098906: {label: water dog}
  n02099029: {label: retriever}
  n02099997: {label: pointer}
  n02100399: {label: setter}
  n02101108: {label: spaniel}
  n02103181: {label: griffon}
  n02103406: {label: working dog}
  n02103841: {label: watchdog}
  n02104029: {label: kuvasz}
  n02104184: {label: attack dog}
  n02104280: {label: housedog}
  n02104365: {label: schipperke}
  n02104523: {label: shepherd dog}
  n02104882: {label: Belgian sheepdog}
  n02105251: {label: briard}
  n02105412: {label: kelpie}
  n02105505: {label: komondor}
  n02105641: {label: Old English sheepdog}
  n02105855: {label: Shetland sheepdog}
  n02106030: {label: collie}
  n02106166: {label: Border collie}
  n02106382: {label: Bouvier des Flandres}
  n02106550: {label: Rottweiler}
  n02106662: {label: German shepherd}
  n02106854: {label: police dog}
  n02106966: {label: pinscher}
  n02107420: {label: Sennenhunde}
  n02107574: {label: Greater Swiss Mountain dog}
  n02107683: {label: Bernese mountain dog}
  n02107908: {label: Appenzeller}
  n02108000: {label: EntleBucher}
  n02108089: {label: boxer}
  n02108254: {label: mastiff}
  n02108422: {label: bull mastiff}
  n02108551: {label: Tibetan mastiff}
  n02108672: {label: bulldog}
  n02108915: {label: French bulldog}
  n02109047: {label: Great Dane}
  n02109150: {label: guide dog}
  n02109256: {label: Seeing Eye dog}
  n02109391: {label: hearing dog}
  n02109525: {label: Saint Bernard}
  n02109687: {label: seizure alert dog}
  n02109811: {label: sled dog}
  n02109961: {label: Eskimo dog}
  n02110063: {label: malamute}
  n02110185: {label: Siberian husky}
  n02110341: {label: dalmatian}
  n02110532: {label: liver spotted dalmatian}
  n02110806: {label: basenji}
  n02110958: {label: pug}
  n02111129: {label: Leonberg}
  n02111277: {label: Newfoundland}
  n02111500: {label: Great Pyrenees}
  n02111626: {label: spitz}
  n02111889: {label: Samoyed}
  n02112018: {label: Pomeranian}
  n02112137: {label: chow}
  n02112350: {label: keeshond}
  n02112497: {label: griffon}
  n02112706: {label: Brabancon griffon}
  n02112826: {label: corgi}
  n02113023: {label: Pembroke}
  n02113186: {label: Cardigan}
  n02113335: {label: poodle}
  n02113624: {label: toy poodle}
  n02113712: {label: miniature poodle}
  n02113799: {label: standard poodle}
  n02113892: {label: large poodle}
  n02113978: {label: Mexican hairless}
  n02158846: {label: flag}
  n02670683: {label: accelerator}
  n02685365: {label: air bag}
  n02701002: {label: ambulance}
  n02737660: {label: arm}
  n02741475: {label: armrest}
  n02758753: {label: auto accessory}
  n02761557: {label: automobile engine}
  n02761834: {label: automobile horn}
  n02767433: {label: back}
  n02814533: {label: beach wagon}
  n02831335: {label: berlin}
  n02873244: {label: boot}
  n02907194: {label: brougham}
  n02911158: {label: buffer}
  n02918595: {label: bumper}
  n02919148: {label: bumper guard}
  n02924554: {label: bus}
  n02928299: {label: butt hinge}
  n02930766: {label: cab}
  n02937958: {label: calash}
  n02953455: {label: cantle}
  n02958343: {label: car}
  n02963821: {label: car door}
  n02965783: {label: car mirror}
  n02970685: {label: car seat}
  n02974219: {label: car window}
  n03061674: {label: cockpit}
  n03079136: {label: compact}
  n03094503: {label: container}
  n03100240: {label: convertible}
  n03100490: {label: conveyance}
  n03119396: {label: coupe}
  n03141065: {label: cruiser}
  n03167153: {label: death seat}
  n03223162: {label: doorlock}
  n03268790: {label: electric}
  n03302938: {label: exhaust}
  n03303333: {label: exhaust manifold}
  n03303510: {label: exhaust pipe}
  n03303669: {label: exhaust valve}
  n03327841: {label: fender}
  n03342961: {label: finisher}
  n03350011: {label: first gear}
  n03366721: {label: floorboard}
  n03404012: {label: funny wagon}
  n03421669: {label: gas guzzler}
  n03424630: {label: gasoline engine}
  n03441345: {label: glove compartment}
  n03448814: {label: Gota Canal}
  n03459775: {label: grille}
  n03472937: {label: gypsy cab}
  n03493219: {label: hardtop}
  n03498662: {label: hatchback}
  n03498781: {label: hatchback}
  n03505207: {label: headrest}
  n03518631: {label: high gear}
  n03521076: {label: hinge}
  n03530910: {label: hood}
  n03531447: {label: hood}
  n03532187: {label: hood ornament}
  n03537412: {label: horn button}
  n03539103: {label: horseless carriage}
  n03543394: {label: hot rod}
  n03572832: {label: inlet manifold}
  n03575240: {label: instrumentality}
  n03594945: {label: jeep}
  n03632577: {label: ladder back}
  n03670208: {label: limousine}
  n03680512: {label: loaner}
  n03696065: {label: luggage compartment}
  n03769967: {label: minicab}
  n03770085: {label: minicar}
  n03770679: {label: minivan}
  n03777568: {label: Model T}
  n03791235: {label: motor vehicle}
  n03796605: {label: mudguard}
  n03824589: {label: night latch}
  n03861842: {label: outside mirror}
  n03863783: {label: overdrive}
  n03870105: {label: pace car}
  n03881534: {label: panda car}
  n03944024: {label: pintle}
  n04027820: {label: put put}
  n04032242: {label: quarterlight}
  n04037443: {label: racer}
  n04059947: {label: rearview mirror}
  n04060065: {label: rear window}
  n04085017: {label: reverse}
  n04097373: {label: roadster}
  n04105438: {label: roof}
  n04119230: {label: rumble seat}
  n04120339: {label: running board}
  n04162706: {label: seat belt}
  n04166281: {label: sedan}
  n04170037: {label: self propelled vehicle}
  n04201733: {label: shooting brake}
  n04218564: {label: silencer}
  n04285008: {label: sports car}
  n04285965: {label: sport utility}
  n04294614: {label: stabilizer bar}
  n04302988: {label: Stanley Steamer}
  n04322801: {label: stock car}
  n04322924: {label: stock car}
  n04333869: {label: strap hinge}
  n04347119: {label: subcompact}
  n04357121: {label: sunroof}
  n04384406: {label: tail fin}
  n04384593: {label: tailgate}
  n04385536: {label: tailpipe}
  n04399846: {label: tee hinge}
  n04425977: {label: third gear}
  n04459122: {label: touring car}
  n04516354: {label: used car}
  n04524313: {label: vehicle}
  n04576211: {label: wheeled vehicle}
  n04588365: {label: window}
  n08491826: {label: administrative district}
  n08544813: {label: country}
  n08552138: {label: district}
  n08630985: {label: region}
  n08696931: {label: European country}
  n08697827: {label: Scandinavian country}
  n08765890: {label: Sweden}
  n08766236: {label: Stockholm}
  n08766455: {label: Malmo}
  n08766571: {label: Lund}
  n08766667: {label: Goteborg}
  n08766846: {label: Uppsala}
  n09333905: {label: Lake Vanern}
  n09732441: {label: Swede}
links:
  - [n00001930, n00001740, is-a]
  - [n00002684, n00001930, is-a]
  - [n00003553, n00002684, is-a]
  - [n00004258, n00003553, is-a]
  - [n00004475, n00004258, is-a]
  - [n00015388, n00004475, is-a]
  - [n00021939, n00003553, is-a]
  - [n00027167, n00002684, is-a]
  - [n01317541, n00015388, is-a]
  - [n01322604, n02084071, is-a]
  - [n01466257, n00015388, is-a]
  - [n01471682, n01466257, is-a]
  - [n01861778, n01471682, is-a]
  - [n01886756, n01861778, is-a]
  - [n02075296, n01886756, is-a]
  - [n02083346, n02075296, is-a]
  - [n02084071, n02083346, is-a]
  - [n02084071, n01317541, is-a]
  - [n02084071, n02158846, has-part]
  - [n02084732, n02084071, is-a]
  - [n02084861, n02084071, is-a]
  - [n02085019, n02084861, is-a]
  - [n02085118, n02084861, is-a]
  - [n02085272, n02084071, is-a]
  - [n02085374, n02084071, is-a]
  - [n02085620, n02085374, is-a]
  - [n02085782, n02085374, is-a]
  - [n02085936, n02085374, is-a]
  - [n02086079, n02085374, is-a]
  - [n02086240, n02085374, is-a]
  - [n02086346, n02085374, is-a]
  - [n02086478, n02086346, is-a]
  - [n02086646, n02086478, is-a]
  - [n02086753, n02086346, is-a]
  - [n02086910, n02086346, is-a]
  - [n02087046, n02085374, is-a]
  - [n02087122, n02084071, is-a]
  - [n02087314, n02087122, is-a]
  - [n02087394, n02087122, is-a]
  - [n02087551, n02087122, is-a]
  - [n02088094, n02087551, is-a]
  - [n02088238, n02087551, is-a]
  - [n02088364, n02087551, is-a]
  - [n02088466, n02087551, is-a]
  - [n02088632, n02087551, is-a]
  - [n02088745, n02087551, is-a]
  - [n02088839, n02087551, is-a]
  - [n02088992, n02088839, is-a]
  - [n02089078, n02088839, is-a]
  - [n02089232, n02087122, is-a]
  - [n02089468, n02089232, is-a]
  - [n02089555, n02087551, is-a]
  - [n02089725, n02089555, is-a]
  - [n02089867, n02089555, is-a]
  - [n02089973, n02089555, is-a]
  - [n02090129, n02087551, is-a]
  - [n02090253, n02087551, is-a]
  - [n02090379, n02087551, is-a]
  - [n02090475, n02087551, is-a]
  - [n02090622, n02090475, is-a]
  - [n02090721, n02090475, is-a]
  - [n02090827, n02087551, is-a]
  - [n02091032, n02090827, is-a]
  - [n02091134, n02090827, is-a]
  - [n02091244, n02087551, is-a]
  - [n02091467, n02087551, is-a]
  - [n02091635, n02087551, is-a]
  - [n02091831, n02087551, is-a]
  - [n02092002, n02087551, is-a]
  - [n02092173, n02087551, is-a]
  - [n02092339, n02087551, is-a]
  - [n02092468, n02087122, is-a]
  - [n02093056, n02092468, is-a]
  - [n02093256, n02093056, is-a]
  - [n02093428, n02093056, is-a]
  - [n02093647, n02092468, is-a]
  - [n02093754, n02092468, is-a]
  - [n02093859, n02092468, is-a]
  - [n02093991, n02092468, is-a]
  - [n02094114, n02092468, is-a]
  - [n02094258, n02092468, is-a]
  - [n02094433, n02092468, is-a]
  - [n02094562, n02092468, is-a]
  - [n02095050, n02092468, is-a]
  - [n02095412, n02092468, is-a]
  - [n02096051, n02092468, is-a]
  - [n02096177, n02092468, is-a]
  - [n02096294, n02092468, is-a]
  - [n02096437, n02092468, is-a]
  - [n02096585, n02092468, is-a]
  - [n02096756, n02092468, is-a]
  - [n02097298, n02092468, is-a]
  - [n02097474, n02092468, is-a]
  - [n02097658, n02092468, is-a]
  - [n02097786, n02092468, is-a]
  - [n02098105, n02092468, is-a]
  - [n02098286, n02092468, is-a]
  - [n02098413, n02092468, is-a]
  - [n02098550, n02087122, is-a]
  - [n02098806, n02098550, is-a]
  - [n02098906, n02098550, is-a]
  - [n02099029, n02098550, is-a]
  - [n02099997, n02098550, is-a]
  - [n02100399, n02098550, is-a]
  - [n02101108, n02098550, is-a]
  - [n02103181, n02098550, is-a]
  - [n02103406, n02084071, is-a]
  - [n02103841, n02103406, is-a]
  - [n02104029, n02103841, is-a]
  - [n02104184, n02103841, is-a]
  - [n02104280, n02103841, is-a]
  - [n02104365, n02103841, is-a]
  - [n02104523, n02103406, is-a]
  - [n02104882, n02104523, is-a]
  - [n02105251, n02104523, is-a]
  - [n02105412, n02104523, is-a]
  - [n02105505, n02104523, is-a]
  - [n02105641, n02104523, is-a]
  - [n02105855, n02104523, is-a]
  - [n02106030, n02104523, is-a]
  - [n02106166, n02104523, is-a]
  - [n02106382, n02104523, is-a]
  - [n02106550, n02104523, is-a]
  - [n02106662, n02104523, is-a]
  - [n02106854, n02103406, is-a]
  - [n02106966, n02103841, is-a]
  - [n02107420, n02103406, is-a]
  - [n02107574, n02107420, is-a]
  - [n02107683, n02107420, is-a]
  - [n02107908, n02107420, is-a]
  - [n02108000, n02107420, is-a]
  - [n02108089, n02103406, is-a]
  - [n02108254, n02103406, is-a]
  - [n02108422, n02103406, is-a]
  - [n02108551, n02108254, is-a]
  - [n02108672, n02103406, is-a]
  - [n02108915, n02108672, is-a]
  - [n02109047, n02103406, is-a]
  - [n02109150, n02103406, is-a]
  - [n02109256, n02109150, is-a]
  - [n02109391, n02103406, is-a]
  - [n02109525, n02103406, is-a]
  - [n02109687, n02103406, is-a]
  - [n02109811, n02103406, is-a]
  - [n02109961, n02103406, is-a]
  - [n02110063, n02109811, is-a]
  - [n02110185, n02109811, is-a]
  - [n02110341, n02084071, is-a]
  - [n02110532, n02110341, is-a]
  - [n02110806, n02084071, is-a]
  - [n02110958, n02084071, is-a]
  - [n02111129, n02084071, is-a]
  - [n02111277, n02084071, is-a]
  - [n02111500, n02084071, is-a]
  - [n02111626, n02084071, is-a]
  - [n02111889, n02111626, is-a]
  - [n02112018, n02111626, is-a]
  - [n02112137, n02111626, is-a]
  - [n02112350, n02111626, is-a]
  - [n02112497, n02084071, is-a]
  - [n02112706, n02112497, is-a]
  - [n02112826, n02084071, is-a]
  - [n02113023, n02112826, is-a]
  - [n02113186, n02112826, is-a]
  - [n02113335, n02084071, is-a]
  - [n02113624, n02113335, is-a]
  - [n02113712, n02113335, is-a]
  - [n02113799, n02113335, is-a]
  - [n02113892, n02113335, is-a]
  - [n02113978, n02084071, is-a]
  - [n02701002, n02958343, is-a]
  - [n02737660, n02741475, is-a]
  - [n02761557, n03302938, has-part]
  - [n02761834, n03537412, has-part]
  - [n02814533, n02958343, is-a]
  - [n02814533, n04384593, has-part]
  - [n02831335, n03670208, is-a]
  - [n02873244, n03696065, is-a]
  - [n02907194, n04166281, is-a]
  - [n02918595, n02919148, has-part]
  - [n02924554, n02958343, is-a]
  - [n02928299, n03521076, is-a]
  - [n02930766, n02958343, is-a]
  - [n02937958, n03531447, is-a]
  - [n02953455, n02767433, is-a]
  - [n02958343, n03791235, is-a]
  - [n02958343, n02670683, has-part]
  - [n02958343, n02685365, has-part]
  - [n02958343, n02758753, has-part]
  - [n02958343, n02761557, has-part]
  - [n02958343, n02761834, has-part]
  - [n02958343, n02911158, has-part]
  - [n02958343, n02918595, has-part]
  - [n02958343, n02963821, has-part]
  - [n02958343, n02965783, has-part]
  - [n02958343, n02970685, has-part]
  - [n02958343, n02974219, has-part]
  - [n02958343, n03327841, has-part]
  - [n02958343, n03350011, has-part]
  - [n02958343, n03366721, has-part]
  - [n02958343, n03424630, has-part]
  - [n02958343, n03441345, has-part]
  - [n02958343, n03459775, has-part]
  - [n02958343, n03518631, has-part]
  - [n02958343, n03530910, has-part]
  - [n02958343, n03696065, has-part]
  - [n02958343, n04060065, has-part]
  - [n02958343, n04085017, has-part]
  - [n02958343, n04105438, has-part]
  - [n02958343, n04120339, has-part]
  - [n02958343, n04294614, has-part]
  - [n02958343, n04357121, has-part]
  - [n02958343, n04384406, has-part]
  - [n02958343, n04425977, has-part]
  - [n02958343, n04588365, has-part]
  - [n02963821, n02741475, has-part]
  - [n02963821, n03223162, has-part]
  - [n02963821, n03521076, has-part]
  - [n02970685, n02767433, has-part]
  - [n02970685, n03505207, has-part]
  - [n02970685, n04162706, has-part]
  - [n02974219, n04588365, is-a]
  - [n03079136, n02958343, is-a]
  - [n03094503, n03575240, is-a]
  - [n03100240, n02958343, is-a]
  - [n03100490, n03575240, is-a]
  - [n03119396, n02958343, is-a]
  - [n03141065, n02958343, is-a]
  - [n03167153, n02970685, is-a]
  - [n03268790, n02958343, is-a]
  - [n03302938, n03303333, has-part]
  - [n03302938, n03303510, has-part]
  - [n03302938, n03303669, has-part]
  - [n03302938, n04218564, has-part]
  - [n03302938, n04385536, has-part]
  - [n03342961, n04037443, is-a]
  - [n03404012, n02701002, is-a]
  - [n03421669, n02958343, is-a]
  - [n03424630, n03572832, has-part]
  - [n03472937, n02930766, is-a]
  - [n03493219, n02958343, is-a]
  - [n03498662, n02963821, is-a]
  - [n03498781, n02958343, is-a]
  - [n03521076, n03944024, has-part]
  - [n03530910, n03532187, has-part]
  - [n03531447, n04105438, is-a]
  - [n03539103, n02958343, is-a]
  - [n03543394, n02958343, is-a]
  - [n03575240, n00021939, is-a]
  - [n03594945, n02958343, is-a]
  - [n03632577, n02767433, is-a]
  - [n03670208, n02958343, is-a]
  - [n03680512, n02958343, is-a]
  - [n03769967, n02930766, is-a]
  - [n03769967, n03770085, is-a]
  - [n03770085, n02958343, is-a]
  - [n03770679, n02958343, is-a]
  - [n03777568, n02958343, is-a]
  - [n03791235, n04170037, is-a]
  - [n03796605, n03327841, is-a]
  - [n03824589, n03223162, is-a]
  - [n03861842, n02965783, is-a]
  - [n03863783, n03518631, is-a]
  - [n03870105, n02958343, is-a]
  - [n03881534, n03141065, is-a]
  - [n04027820, n03424630, is-a]
  - [n04032242, n02974219, is-a]
  - [n04037443, n02958343, is-a]
  - [n04037443, n03061674, has-part]
  - [n04059947, n02965783, is-a]
  - [n04060065, n02974219, is-a]
  - [n04097373, n02958343, is-a]
  - [n04097373, n04119230, has-part]
  - [n04166281, n02958343, is-a]
  - [n04170037, n04576211, is-a]
  - [n04201733, n02814533, is-a]
  - [n04285008, n02958343, is-a]
  - [n04285965, n02958343, is-a]
  - [n04302988, n02958343, is-a]
  - [n04322801, n04037443, is-a]
  - [n04322924, n02958343, is-a]
  - [n04333869, n03521076, is-a]
  - [n04347119, n02958343, is-a]
  - [n04399846, n03521076, is-a]
  - [n04459122, n02958343, is-a]
  - [n04516354, n02958343, is-a]
  - [n04524313, n03100490, is-a]
  - [n04576211, n04524313, is-a]
  - [n04576211, n03094503, is-a]
  - [n08491826, n08552138, is-a]
  - [n08544813, n08491826, is-a]
  - [n08552138, n08630985, is-a]
  - [n08630985, n00027167, is-a]
  - [n08696931, n08544813, is-a]
  - [n08697827, n08696931, is-a]
  - [n08765890, n08697827, instance-of]
  - [n08765890, n03448814, has-part]
  - [n08765890, n08766236, has-part]
  - [n08765890, n08766455, has-part]
  - [n08765890, n08766571, has-part]
  - [n08765890, n08766667, has-part]
  - [n08765890, n08766846, has-part]
  - [n08765890, n09333905, has-part]
  - [n08765890, n09732441, has-member]
tags:
  "entity": [n00001740]
  "physical entity": [n00001930]
  "object": [n00002684]
  "physical object": [n00002684]
  "whole": [n00003553]
  "unit": [n00003553]
  "living thing": [n00004258]
  "animate thing": [n00004258]
  "organism": [n00004475]
  "being": [n00004475]
  "animal": [n00015388]
  "animate being": [n00015388]
  "beast": [n00015388]
  "brute": [n00015388]
  "creature": [n00015388]
  "fauna": [n00015388]
  "artifact": [n00021939]
  "artefact": [n00021939]
  "location": [n00027167]
  "domestic animal": [n01317541]
  "domesticated animal": [n01317541]
  "puppy": [n01322604]
  "chordate": [n01466257]
  "vertebrate": [n01471682]
  "craniate": [n01471682]
  "mammal": [n01861778]
  "mammalian": [n01861778]
  "placental": [n01886756]
  "placental mammal": [n01886756]
  "eutherian": [n01886756]
  "eutherian mammal": [n01886756]
  "carnivore": [n02075296]
  "canine": [n02083346]
  "canid": [n02083346]
  "dog": [n02084071]
  "domestic dog": [n02084071]
  "canis familiaris": [n02084071]
  "pooch": [n02084732]
  "doggie": [n02084732]
  "doggy": [n02084732]
  "barker": [n02084732]
  "bow-wow": [n02084732]
  "cur": [n02084861]
  "mongrel": [n02084861]
  "mutt": [n02084861]
  "feist": [n02085019]
  "fice": [n02085019]
  "pariah dog": [n02085118]
  "pye-dog": [n02085118]
  "pie-dog": [n02085118]
  "lapdog": [n02085272]
  "toy dog": [n02085374]
  "toy": [n02085374]
  "chihuahua": [n02085620]
  "japanese spaniel": [n02085782]
  "maltese dog": [n02085936]
  "maltese terrier": [n02085936]
  "maltese": [n02085936]
  "pekinese": [n02086079]
  "pekingese": [n02086079]
  "peke": [n02086079]
  "shih-tzu": [n02086240]
  "toy spaniel": [n02086346]
  "english toy spaniel": [n02086478]
  "blenheim spaniel": [n02086646]
  "king charles spaniel": [n02086753]
  "papillon": [n02086910]
  "toy terrier": [n02087046]
  "hunting dog": [n02087122]
  "courser": [n02087314]
  "rhodesian ridgeback": [n02087394]
  "hound": [n02087551]
  "hound dog": [n02087551]
  "afghan hound": [n02088094]
  "afghan": [n02088094]
  "basset": [n02088238]
  "basset hound": [n02088238]
  "beagle": [n02088364]
  "bloodhound": [n02088466]
  "sleuthhound": [n02088466]
  "bluetick": [n02088632]
  "boarhound": [n02088745]
  "coonhound": [n02088839]
  "coondog": [n02088992]
  "black-and-tan coonhound": [n02089078]
  "dachshund": [n02089232]
  "dachsie": [n02089232]
  "badger dog": [n02089232]
  "sausage dog": [n02089468]
  "sausage hound": [n02089468]
  "foxhound": [n02089555]
  "american foxhound": [n02089725]
  "walker hound": [n02089867]
  "walker foxhound": [n02089867]
  "english foxhound": [n02089973]
  "harrier": [n02090129]
  "plott hound": [n02090253]
  "redbone": [n02090379]
  "wolfhound": [n02090475]
  "borzoi": [n02090622]
  "russian wolfhound": [n02090622]
  "irish wolfhound": [n02090721]
  "greyhound": [n02090827]
  "italian greyhound": [n02091032]
  "whippet": [n02091134]
  "ibizan hound": [n02091244]
  "ibizan podenco": [n02091244]
  "norwegian elkhound": [n02091467]
  "elkhound": [n02091467]
  "otterhound": [n02091635]
  "otter hound": [n02091635]
  "saluki": [n02091831]
  "gazelle hound": [n02091831]
  "scottish deerhound": [n02092002]
  "deerhound": [n02092002]
  "staghound": [n02092173]
  "weimaraner": [n02092339]
  "terrier": [n02092468]
  "bullterrier": [n02093056]
  "bull terrier": [n02093056]
  "staffordshire bullterrier": [n02093256]
  "staffordshire bull terrier": [n02093256]
  "american staffordshire terrier": [n02093428]
  "staffordshire terrier": [n02093428]
  "american pit bull terrier": [n02093428]
  "pit bull terrier": [n02093428]
  "bedlington terrier": [n02093647]
  "border terrier": [n02093754]
  "kerry blue terrier": [n02093859]
  "irish terrier": [n02093991]
  "norfolk terrier": [n02094114]
  "norwich terrier": [n02094258]
  "yorkshire terrier": [n02094433]
  "rat terrier": [n02094562]
  "ratter": [n02094562]
  "fox terrier": [n02095050]
  "wirehair": [n02095412]
  "wirehaired terrier": [n02095412]
  "wire-haired terrier": [n02095412]
  "airedale": [n02096051]
  "airedale terrier": [n02096051]
  "cairn": [n02096177]
  "cairn terrier": [n02096177]
  "australian terrier": [n02096294]
  "dandie dinmont": [n02096437]
  "dandie dinmont terrier": [n02096437]
  "boston bull": [n02096585]
  "boston terrier": [n02096585]
  "schnauzer": [n02096756]
  "scotch terrier": [n02097298]
  "scottish terrier": [n02097298]
  "scottie": [n02097298]
  "tibetan terrier": [n02097474]
  "chrysanthemum dog": [n02097474]
  "silky terrier": [n02097658]
  "sydney silky": [n02097658]
  "skye terrier": [n02097786]
  "soft-coated wheaten terrier": [n02098105]
  "west highland white terrier": [n02098286]
  "lhasa": [n02098413]
  "lhasa apso": [n02098413]
  "sporting dog": [n02098550]
  "gun dog": [n02098550]
  "bird dog": [n02098806]
  "water dog": [n02098906]
  "retriever": [n02099029]
  "pointer": [n02099997]
  "spanish pointer": [n02099997]
  "setter": [n02100399]
  "spaniel": [n02101108]
  "griffon": [n02103181, n02112497]
  "wire-haired pointing griffon": [n02103181]
  "working dog": [n02103406]
  "watchdog": [n02103841]
  "guard dog": [n02103841]
  "kuvasz": [n02104029]
  "attack dog": [n02104184]
  "housedog": [n02104280]
  "schipperke": [n02104365]
  "shepherd dog": [n02104523]
  "sheepdog": [n02104523]
  "sheep dog": [n02104523]
  "belgian sheepdog": [n02104882]
  "belgian shepherd": [n02104882]
  "briard": [n02105251]
  "kelpie": [n02105412]
  "komondor": [n02105505]
  "old english sheepdog": [n02105641]
  "bobtail": [n02105641]
  "shetland sheepdog": [n02105855]
  "shetland sheep dog": [n02105855]
  "shetland": [n02105855]
  "collie": [n02106030]
  "border collie": [n02106166]
  "bouvier des flandres": [n02106382]
  "bouviers des flandres": [n02106382]
  "rottweiler": [n02106550]
  "german shepherd": [n02106662]
  "german shepherd dog": [n02106662]
  "german police dog": [n02106662]
  "alsatian": [n02106662]
  "police dog": [n02106854]
  "pinscher": [n02106966]
  "sennenhunde": [n02107420]
  "greater swiss mountain dog": [n02107574]
  "bernese mountain dog": [n02107683]
  "appenzeller": [n02107908]
  "entlebucher": [n02108000]
  "boxer": [n02108089]
  "mastiff": [n02108254]
  "bull mastiff": [n02108422]
  "tibetan mastiff": [n02108551]
  "bulldog": [n02108672]
  "english bulldog": [n02108672]
  "french bulldog": [n02108915]
  "great dane": [n02109047]
  "guide dog": [n02109150]
  "seeing eye dog": [n02109256]
  "hearing dog": [n02109391]
  "saint bernard": [n02109525]
  "st bernard": [n02109525]
  "seizure-alert dog": [n02109687]
  "sled dog": [n02109811]
  "sledge dog": [n02109811]
  "eskimo dog": [n02109961]
  "husky": [n02109961]
  "malamute": [n02110063]
  "malemute": [n02110063]
  "alaskan malamute": [n02110063]
  "siberian husky": [n02110185]
  "dalmatian": [n02110341]
  "coach dog": [n02110341]
  "carriage dog": [n02110341]
  "liver-spotted dalmatian": [n02110532]
  "basenji": [n02110806]
  "pug": [n02110958]
  "pug-dog": [n02110958]
  "leonberg": [n02111129]
  "newfoundland": [n02111277]
  "newfoundland dog": [n02111277]
  "great pyrenees": [n02111500]
  "spitz": [n02111626]
  "samoyed": [n02111889]
  "samoyede": [n02111889]
  "pomeranian": [n02112018]
  "chow": [n02112137]
  "chow chow": [n02112137]
  "keeshond": [n02112350]
  "brussels griffon": [n02112497]
  "belgian griffon": [n02112497]
  "brabancon griffon": [n02112706]
  "corgi": [n02112826]
  "welsh corgi": [n02112826]
  "pembroke": [n02113023]
  "pembroke welsh corgi": [n02113023]
  "cardigan": [n02113186]
  "cardigan welsh corgi": [n02113186]
  "poodle": [n02113335]
  "poodle dog": [n02113335]
  "toy poodle": [n02113624]
  "miniature poodle": [n02113712]
  "standard poodle": [n02113799]
  "large poodle": [n02113892]
  "mexican hairless": [n02113978]
  "flag": [n02158846]
  "accelerator": [n02670683]
  "accelerator pedal": [n02670683]
  "gas pedal": [n02670683]
  "gas": [n02670683]
  "throttle": [n02670683]
  "gun": [n02670683]
  "air bag": [n02685365]
  "ambulance": [n02701002]
  "arm": [n02737660]
  "armrest": [n02741475]
  "auto accessory": [n02758753]
  "automobile engine": [n02761557]
  "automobile horn": [n02761834]
  "car horn": [n02761834]
  "motor horn": [n02761834]
  "horn": [n02761834]
  "hooter": [n02761834]
  "back": [n02767433]
  "backrest": [n02767433]
  "beach wagon": [n02814533]
  "station wagon": [n02814533]
  "wagon": [n02814533]
  "estate car": [n02814533]
  "beach waggon": [n02814533]
  "station waggon": [n02814533]
  "waggon": [n02814533]
  "berlin": [n02831335]
  "boot": [n02873244]
  "brougham": [n02907194]
  "buffer": [n02911158]
  "fender": [n02911158, n03327841]
  "bumper": [n02918595]
  "bumper guard": [n02919148]
  "bus": [n02924554]
  "jalopy": [n02924554]
  "heap": [n02924554]
  "butt hinge": [n02928299]
  "cab": [n02930766]
  "hack": [n02930766]
  "taxi": [n02930766]
  "taxicab": [n02930766]
  "calash": [n02937958]
  "caleche": [n02937958]
  "calash top": [n02937958]
  "cantle": [n02953455]
  "car": [n02958343]
  "auto": [n02958343]
  "automobile": [n02958343]
  "machine": [n02958343]
  "motorcar": [n02958343]
  "car door": [n02963821]
  "car mirror": [n02965783]
  "car seat": [n02970685]
  "car window": [n02974219]
  "cockpit": [n03061674]
  "compact": [n03079136]
  "compact car": [n03079136]
  "container": [n03094503]
  "convertible": [n03100240]
  "conveyance": [n03100490]
  "transport": [n03100490]
  "coupe": [n03119396]
  "cruiser": [n03141065]
  "police cruiser": [n03141065]
  "patrol car": [n03141065]
  "police car": [n03141065]
  "prowl car": [n03141065]
  "squad car": [n03141065]
  "death seat": [n03167153]
  "doorlock": [n03223162]
  "electric": [n03268790]
  "electric automobile": [n03268790]
  "electric car": [n03268790]
  "exhaust": [n03302938]
  "exhaust system": [n03302938]
  "exhaust manifold": [n03303333]
  "exhaust pipe": [n03303510]
  "exhaust valve": [n03303669]
  "wing": [n03327841]
  "finisher": [n03342961]
  "first gear": [n03350011]
  "first": [n03350011]
  "low gear": [n03350011]
  "low": [n03350011]
  "floorboard": [n03366721]
  "funny wagon": [n03404012]
  "gas guzzler": [n03421669]
  "gasoline engine": [n03424630]
  "petrol engine": [n03424630]
  "glove compartment": [n03441345]
  "gota canal": [n03448814]
  "grille": [n03459775]
  "radiator grille": [n03459775]
  "gypsy cab": [n03472937]
  "hardtop": [n03493219]
  "hatchback": [n03498662, n03498781]
  "hatchback door": [n03498662]
  "headrest": [n03505207]
  "head restraint": [n03505207]
  "high gear": [n03518631]
  "high": [n03518631]
  "hinge": [n03521076]
  "flexible joint": [n03521076]
  "hood": [n03530910, n03531447]
  "bonnet": [n03530910]
  "cowl": [n03530910]
  "cowling": [n03530910]
  "hood ornament": [n03532187]
  "horn button": [n03537412]
  "horseless carriage": [n03539103]
  "hot rod": [n03543394]
  "hot-rod": [n03543394]
  "inlet manifold": [n03572832]
  "instrumentality": [n03575240]
  "instrumentation": [n03575240]
  "jeep": [n03594945]
  "landrover": [n03594945]
  "ladder-back": [n03632577]
  "limousine": [n03670208]
  "limo": [n03670208]
  "loaner": [n03680512]
  "luggage compartment": [n03696065]
  "automobile trunk": [n03696065]
  "trunk": [n03696065]
  "minicab": [n03769967]
  "minicar": [n03770085]
  "minivan": [n03770679]
  "model t": [n03777568]
  "motor vehicle": [n03791235]
  "automotive vehicle": [n03791235]
  "mudguard": [n03796605]
  "splash guard": [n03796605]
  "splash-guard": [n03796605]
  "night latch": [n03824589]
  "outside mirror": [n03861842]
  "overdrive": [n03863783]
  "pace car": [n03870105]
  "panda car": [n03881534]
  "pintle": [n03944024]
  "put-put": [n04027820]
  "quarterlight": [n04032242]
  "racer": [n04037443]
  "race car": [n04037443]
  "racing car": [n04037443]
  "rearview mirror": [n04059947]
  "rear window": [n04060065]
  "reverse": [n04085017]
  "reverse gear": [n04085017]
  "roadster": [n04097373]
  "runabout": [n04097373]
  "two-seater": [n04097373]
  "roof": [n04105438]
  "rumble seat": [n04119230]
  "running board": [n04120339]
  "seat belt": [n04162706]
  "seatbelt": [n04162706]
  "sedan": [n04166281]
  "saloon": [n04166281]
  "self-propelled vehicle": [n04170037]
  "shooting brake": [n04201733]
  "silencer": [n04218564]
  "muffler": [n04218564]
  "sports car": [n04285008]
  "sport car": [n04285008]
  "sport utility": [n04285965]
  "sport utility vehicle": [n04285965]
  "s.u.v.": [n04285965]
  "suv": [n04285965]
  "stabilizer bar": [n04294614]
  "anti-sway bar": [n04294614]
  "stanley steamer": [n04302988]
  "stock car": [n04322801, n04322924]
  "strap hinge": [n04333869]
  "joint hinge": [n04333869]
  "subcompact": [n04347119]
  "subcompact car": [n04347119]
  "sunroof": [n04357121]
  "sunshine-roof": [n04357121]
  "tail fin": [n04384406]
  "tailfin": [n04384406]
  "fin": [n04384406]
  "tailgate": [n04384593]
  "tailboard": [n04384593]
  "tailpipe": [n04385536]
  "tee hinge": [n04399846]
  "t hinge": [n04399846]
  "third gear": [n04425977]
  "third": [n04425977]
  "touring car": [n04459122]
  "phaeton": [n04459122]
  "tourer": [n04459122]
  "used-car": [n04516354]
  "secondhand car": [n04516354]
  "vehicle": [n04524313]
  "wheeled vehicle": [n04576211]
  "window": [n04588365]
  "administrative district": [n08491826]
  "administrative division": [n08491826]
  "territorial division": [n08491826]
  "country": [n08544813]
  "state": [n08544813]
  "land": [n08544813]
  "district": [n08552138]
  "territory": [n08552138]
  "territorial dominion": [n08552138]
  "dominion": [n08552138]
  "region": [n08630985]
  "european country": [n08696931]
  "european nation": [n08696931]
  "scandinavian country": [n08697827]
  "scandinavian nation": [n08697827]
  "sweden": [n08765890]
  "kingdom of sweden": [n08765890]
  "sverige": [n08765890]
  "stockholm": [n08766236]
  "capital of sweden": [n08766236]
  "malmo": [n08766455]
  "lund": [n08766571]
  "goteborg": [n08766667]
  "goeteborg": [n08766667]
  "gothenburg": [n08766667]
  "uppsala": [n08766846]
  "upsala": [n08766846]
  "lake vanern": [n09333905]
  "vanern": [n09333905]
  "swede": [n09732441]
